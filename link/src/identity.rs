//! A side's own key pair and self-signed certificate, generated on first use and stored in the config
//! directory the caller passes in (`<role>-key.der` and `<role>-certificate.der`, both mode 0600 in a 0700
//! directory, written and read as [`crate::files`] describes). A stored pair is checked when it is loaded:
//! the certificate must parse and belong to the key, so a damaged file is named at once rather than
//! surfacing later as an anonymous "invalid peer certificate".
//!
//! The private key never leaves this type except into rustls, and its `Debug` shows only the fingerprint.

use std::fmt;
use std::path::{Path, PathBuf};

use rustls::pki_types::{CertificateDer, PrivateKeyDer, PrivatePkcs8KeyDer};

use crate::error::LinkError;
use crate::files::{self, Privacy};
use crate::fingerprint::Fingerprint;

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
        files::private_directory(directory)?;
        let key = files::read_checked(&key_path, Privacy::Secret)?;
        let certificate = files::read_checked(&certificate_path, Privacy::Public)?;
        match (certificate, key) {
            (Some(certificate), Some(key)) => Self::check(&certificate_path, certificate, &key_path, key),
            (None, None) => {
                let identity = Self::generate(role)?;
                files::write_private(&key_path, &identity.key)?;
                files::write_private(&certificate_path, &identity.certificate)?;
                Ok(identity)
            }
            (Some(_), None) => Err(Self::half(&key_path, &certificate_path)),
            (None, Some(_)) => Err(Self::half(&certificate_path, &key_path)),
        }
    }

    fn half(missing: &Path, present: &Path) -> LinkError {
        LinkError::BadKeyFile {
            path: missing.to_owned(),
            reason: format!(
                "missing, but {} exists; restore it, or remove both to generate a new identity (which \
                 must then be paired again)",
                present.display()
            ),
        }
    }

    fn paths(directory: &Path, role: Role) -> (PathBuf, PathBuf) {
        let stem = role.file_stem();
        (
            directory.join(format!("{stem}-certificate.der")),
            directory.join(format!("{stem}-key.der")),
        )
    }

    /// Check that the pair is usable now rather than at the first handshake: the key loads, the
    /// certificate parses, and the certificate is the key's.
    fn check(
        certificate_path: &Path,
        certificate: Vec<u8>,
        key_path: &Path,
        key: Vec<u8>,
    ) -> Result<Self, LinkError> {
        let provider = crate::transport::provider();
        let private = PrivateKeyDer::Pkcs8(PrivatePkcs8KeyDer::from(key.clone()));
        let signing =
            provider
                .key_provider
                .load_private_key(private)
                .map_err(|error| LinkError::BadKeyFile {
                    path: key_path.to_owned(),
                    reason: format!("not a usable PKCS#8 key ({error})"),
                })?;
        let certificate = CertificateDer::from(certificate);
        let pair = rustls::sign::CertifiedKey::new(vec![certificate.clone()], signing);
        match pair.keys_match() {
            Ok(()) => {}
            // The signing key cannot give its public half: nothing to compare, the parse is still due.
            Err(rustls::Error::InconsistentKeys(rustls::InconsistentKeys::Unknown)) => {
                rustls::server::ParsedCertificate::try_from(&certificate)
                    .map_err(|error| Self::unparsable(certificate_path, &error))?;
            }
            Err(rustls::Error::InconsistentKeys(_)) => {
                return Err(LinkError::BadKeyFile {
                    path: certificate_path.to_owned(),
                    reason: format!(
                        "this certificate is not the one of the key in {}; restore the matching pair, \
                         or remove both to generate a new identity (which must then be paired again)",
                        key_path.display()
                    ),
                });
            }
            Err(error) => return Err(Self::unparsable(certificate_path, &error)),
        }
        Ok(Self::from_parts(certificate, key))
    }

    fn unparsable(certificate_path: &Path, error: &rustls::Error) -> LinkError {
        LinkError::BadKeyFile {
            path: certificate_path.to_owned(),
            reason: format!("not a DER X.509 certificate ({error})"),
        }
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
