//! A side's own key pair and self-signed certificate, generated on first use and stored in the config
//! directory the caller passes in (`<role>-key.der`, mode 0600, and `<role>-certificate.der`).
//!
//! The private key never leaves this type except into rustls, and its `Debug` shows only the fingerprint.

use std::fmt;
use std::path::{Path, PathBuf};

use rustls::pki_types::{CertificateDer, PrivateKeyDer, PrivatePkcs8KeyDer};

use crate::error::LinkError;
use crate::fingerprint::Fingerprint;
use crate::storage::write_atomically;

/// Which side an identity belongs to; it names the files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The robot-side agent (QUIC server).
    Agent,
    /// The operator station (QUIC client).
    Station,
}

impl Role {
    fn file_stem(self) -> &'static str {
        match self {
            Role::Agent => "agent",
            Role::Station => "station",
        }
    }
}

/// A key pair with its certificate.
pub struct Identity {
    certificate: CertificateDer<'static>,
    key: Vec<u8>,
    fingerprint: Fingerprint,
}

impl fmt::Debug for Identity {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        formatter
            .debug_struct("Identity")
            .field("fingerprint", &self.fingerprint)
            .field("key", &"<redacted>")
            .finish()
    }
}

impl Clone for Identity {
    fn clone(&self) -> Self {
        Identity {
            certificate: self.certificate.clone(),
            key: self.key.clone(),
            fingerprint: self.fingerprint,
        }
    }
}

impl Identity {
    /// A fresh identity that is never stored (tests and the in-process loopback).
    pub fn generate(role: Role) -> Result<Self, LinkError> {
        let name = format!("nao-{}", role.file_stem());
        let certified = rcgen::generate_simple_self_signed(vec![name])
            .map_err(|error| LinkError::KeyGeneration(error.to_string()))?;
        let certificate = certified.cert.der().clone();
        let key = certified.signing_key.serialize_der();
        Ok(Self::from_parts(certificate, key))
    }

    fn from_parts(certificate: CertificateDer<'static>, key: Vec<u8>) -> Self {
        let fingerprint = Fingerprint::of_certificate(&certificate);
        Identity {
            certificate,
            key,
            fingerprint,
        }
    }

    /// Load the identity stored in `directory`, or generate and store one there if there is none.
    pub fn load_or_generate(directory: &Path, role: Role) -> Result<Self, LinkError> {
        let (certificate_path, key_path) = Self::paths(directory, role);
        if certificate_path.exists() || key_path.exists() {
            return Self::load(&certificate_path, &key_path);
        }
        std::fs::create_dir_all(directory).map_err(|source| LinkError::File {
            operation: "creating config directory",
            path: directory.to_owned(),
            source,
        })?;
        let identity = Self::generate(role)?;
        write_atomically(&key_path, &identity.key, true)?;
        write_atomically(&certificate_path, &identity.certificate, false)?;
        Ok(identity)
    }

    fn paths(directory: &Path, role: Role) -> (PathBuf, PathBuf) {
        let stem = role.file_stem();
        (
            directory.join(format!("{stem}-certificate.der")),
            directory.join(format!("{stem}-key.der")),
        )
    }

    fn load(certificate_path: &Path, key_path: &Path) -> Result<Self, LinkError> {
        let read = |path: &Path| {
            std::fs::read(path).map_err(|source| LinkError::File {
                operation: "reading",
                path: path.to_owned(),
                source,
            })
        };
        let certificate = read(certificate_path)?;
        let key = read(key_path)?;
        if certificate.is_empty() {
            return Err(LinkError::BadKeyFile {
                path: certificate_path.to_owned(),
                reason: "empty".into(),
            });
        }
        // Check that the pair is usable now rather than at the first handshake.
        let provider = crate::transport::provider();
        let private = PrivateKeyDer::Pkcs8(PrivatePkcs8KeyDer::from(key.clone()));
        provider
            .key_provider
            .load_private_key(private)
            .map_err(|error| LinkError::BadKeyFile {
                path: key_path.to_owned(),
                reason: format!("not a usable PKCS#8 key ({error})"),
            })?;
        Ok(Self::from_parts(CertificateDer::from(certificate), key))
    }

    /// This identity's fingerprint, to give to the peer for pinning.
    pub fn fingerprint(&self) -> Fingerprint {
        self.fingerprint
    }

    /// The certificate chain for rustls.
    pub(crate) fn certificate_chain(&self) -> Vec<CertificateDer<'static>> {
        vec![self.certificate.clone()]
    }

    /// The private key for rustls.
    pub(crate) fn private_key(&self) -> PrivateKeyDer<'static> {
        PrivateKeyDer::Pkcs8(PrivatePkcs8KeyDer::from(self.key.clone()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_identity_is_generated_once_and_reloaded() {
        let directory = std::env::temp_dir().join(format!("link-identity-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&directory);
        let first = Identity::load_or_generate(&directory, Role::Agent).expect("generates");
        let second = Identity::load_or_generate(&directory, Role::Agent).expect("loads");
        assert_eq!(first.fingerprint(), second.fingerprint());
        let station = Identity::load_or_generate(&directory, Role::Station).expect("generates");
        assert_ne!(first.fingerprint(), station.fingerprint());
        let debug = format!("{first:?}");
        assert!(
            debug.contains("redacted") && !debug.contains(&format!("{:?}", &first.key[..8])),
            "{debug}"
        );
        std::fs::write(directory.join("agent-key.der"), b"garbage").expect("writes");
        let error = Identity::load_or_generate(&directory, Role::Agent).expect_err("garbage key");
        assert!(error.to_string().contains("agent-key.der"), "{error}");
        let _ = std::fs::remove_dir_all(&directory);
    }
}
