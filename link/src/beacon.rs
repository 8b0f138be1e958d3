//! The discovery beacon: a small UDP datagram an agent sends once a second (broadcast on the robots'
//! network, or to a given address), so that the station can list the robots it sees, paired or not,
//! each with its fingerprint (`station discover`, docs/fleet.md).
//!
//! It is signed with the agent's own key, the one its pinned certificate holds, and carries that
//! certificate: the receiver hashes the certificate (the fingerprint) and checks the signature against
//! its public key. An agent that does not hold a paired robot's private key therefore cannot send a
//! beacon that verifies under that robot's fingerprint. The signature covers a context string of its own
//! (so it can never pass as a TLS handshake signature, nor one of those as a beacon) and a send time and
//! sequence number, so a receiver can refuse stale copies. A replayed beacon within the freshness window
//! can still make a robot seem to be at another address; that only matters for the hint shown, since
//! connecting still requires the pinned QUIC handshake.
//!
//! Layout: `NAOB`, version 1, the certificate (u16 length + DER), the body (u16 length + postcard of
//! [`Beacon`]), the signature scheme (u16, TLS numbering) and the signature (u16 length + bytes).
//! At most [`MAX_SIZE`] bytes.

use rustls::SignatureScheme;
use rustls::pki_types::CertificateDer;
use serde::{Deserialize, Serialize};

use crate::fingerprint::Fingerprint;
use crate::identity::Identity;

/// The UDP port beacons go to by default (one above the agent's link port).
pub const DEFAULT_BEACON_PORT: u16 = 47801;

/// The largest beacon sent or read.
pub const MAX_SIZE: usize = 1200;

const MAGIC: &[u8; 4] = b"NAOB";
const VERSION: u8 = 1;
const CONTEXT: &[u8] = b"nao-station discovery beacon v1\0";

/// What an agent says about itself.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Beacon {
    /// The robot's name (its host name unless the agent is given one).
    pub name: String,
    /// The UDP port its link listens on.
    pub link_port: u16,
    /// The agent's software (`agent 0.1.0`).
    pub software: String,
    /// Counts up from 0 at the agent's start.
    pub sequence: u64,
    /// The agent's wall clock when sent, ms since 1970 (a robot's clock may be wrong: see [`VerifiedBeacon`]).
    pub sent_unix_ms: u64,
}

/// A beacon whose signature verified: its fingerprint is the sender's.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VerifiedBeacon {
    /// The fingerprint of the certificate that signed it.
    pub fingerprint: Fingerprint,
    /// What it says.
    pub beacon: Beacon,
}

/// Why a datagram is not a valid beacon.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BeaconError {
    /// Not a beacon at all (wrong magic, version or size).
    #[error("not a beacon: {0}")]
    Malformed(String),
    /// The signature does not verify under the certificate it carries.
    #[error(
        "the beacon of {fingerprint} has a signature that does not verify ({reason}): a forgery or damage"
    )]
    BadSignature {
        /// The fingerprint it claims.
        fingerprint: Fingerprint,
        /// What the verifier said.
        reason: String,
    },
    /// The agent's key cannot sign.
    #[error("cannot sign the beacon: {0}")]
    Signing(String),
}

/// The schemes a beacon may be signed with: those TLS 1.3 allows for the key types rcgen makes.
const SCHEMES: [SignatureScheme; 5] = [
    SignatureScheme::ECDSA_NISTP256_SHA256,
    SignatureScheme::ECDSA_NISTP384_SHA384,
    SignatureScheme::ED25519,
    SignatureScheme::RSA_PSS_SHA256,
    SignatureScheme::RSA_PSS_SHA384,
];

fn push_block(out: &mut Vec<u8>, bytes: &[u8]) -> Result<(), BeaconError> {
    let length = u16::try_from(bytes.len())
        .map_err(|_| BeaconError::Malformed(format!("a field of {} bytes", bytes.len())))?;
    out.extend_from_slice(&length.to_le_bytes());
    out.extend_from_slice(bytes);
    Ok(())
}

fn signed_message(signed_part: &[u8]) -> Vec<u8> {
    let mut message = Vec::with_capacity(CONTEXT.len() + signed_part.len());
    message.extend_from_slice(CONTEXT);
    message.extend_from_slice(signed_part);
    message
}

fn read_block<'a>(datagram: &'a [u8], at: &mut usize) -> Result<&'a [u8], BeaconError> {
    let truncated = || BeaconError::Malformed("truncated".to_owned());
    let length = datagram
        .get(*at..*at + 2)
        .map(|bytes| usize::from(u16::from_le_bytes([bytes[0], bytes[1]])))
        .ok_or_else(truncated)?;
    let bytes = datagram.get(*at + 2..*at + 2 + length).ok_or_else(truncated)?;
    *at += 2 + length;
    Ok(bytes)
}

impl Beacon {
    /// Encode and sign with `identity` (the agent's).
    pub fn sign(&self, identity: &Identity) -> Result<Vec<u8>, BeaconError> {
        let certificate = identity
            .certificate_chain()
            .into_iter()
            .next()
            .ok_or_else(|| BeaconError::Signing("no certificate".into()))?;
        let body = postcard::to_stdvec(self).map_err(|error| BeaconError::Signing(error.to_string()))?;
        let mut out = Vec::with_capacity(MAX_SIZE);
        out.extend_from_slice(MAGIC);
        out.push(VERSION);
        push_block(&mut out, certificate.as_ref())?;
        push_block(&mut out, &body)?;
        let key = crate::transport::provider()
            .key_provider
            .load_private_key(identity.private_key())
            .map_err(|error| BeaconError::Signing(error.to_string()))?;
        let signer = key.choose_scheme(&SCHEMES).ok_or_else(|| {
            BeaconError::Signing("the key supports none of ECDSA P-256/P-384, Ed25519, RSA-PSS".into())
        })?;
        let signature = signer
            .sign(&signed_message(&out))
            .map_err(|error| BeaconError::Signing(error.to_string()))?;
        out.extend_from_slice(&u16::from(signer.scheme()).to_le_bytes());
        push_block(&mut out, &signature)?;
        if out.len() > MAX_SIZE {
            return Err(BeaconError::Signing(format!(
                "the beacon is {} bytes, more than {MAX_SIZE}",
                out.len()
            )));
        }
        Ok(out)
    }

    /// Decode `datagram` and check its signature. Never panics on any input.
    pub fn verify(datagram: &[u8]) -> Result<VerifiedBeacon, BeaconError> {
        let malformed = |what: &str| BeaconError::Malformed(what.to_owned());
        if datagram.len() > MAX_SIZE {
            return Err(malformed("too long"));
        }
        if datagram.len() < 5 || &datagram[..4] != MAGIC {
            return Err(malformed("no NAOB magic"));
        }
        if datagram[4] != VERSION {
            return Err(BeaconError::Malformed(format!(
                "version {}, not {VERSION}",
                datagram[4]
            )));
        }
        let mut at = 5;
        let block = |at: &mut usize| read_block(datagram, at);
        let certificate = block(&mut at)?;
        let body = block(&mut at)?;
        let signed_end = at;
        let scheme = datagram
            .get(at..at + 2)
            .map(|bytes| SignatureScheme::from(u16::from_le_bytes([bytes[0], bytes[1]])))
            .ok_or_else(|| malformed("truncated"))?;
        at += 2;
        let signature = block(&mut at)?;
        if at != datagram.len() {
            return Err(malformed("bytes after the signature"));
        }
        let fingerprint = Fingerprint::of_certificate(certificate);
        let bad = |reason: String| BeaconError::BadSignature { fingerprint, reason };
        let certificate = CertificateDer::from(certificate);
        let parsed = webpki::EndEntityCert::try_from(&certificate)
            .map_err(|error| bad(format!("certificate: {error}")))?;
        let provider = crate::transport::provider();
        let candidates = provider
            .signature_verification_algorithms
            .mapping
            .iter()
            .find(|(known, _)| *known == scheme)
            .map(|(_, candidates)| *candidates)
            .ok_or_else(|| bad(format!("unsupported scheme {scheme:?}")))?;
        let message = signed_message(&datagram[..signed_end]);
        let verified = candidates
            .iter()
            .any(|algorithm| parsed.verify_signature(*algorithm, &message, signature).is_ok());
        if !verified {
            return Err(bad("signature".into()));
        }
        let beacon: Beacon =
            postcard::from_bytes(body).map_err(|error| BeaconError::Malformed(format!("body: {error}")))?;
        Ok(VerifiedBeacon { fingerprint, beacon })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identity::Role;

    fn beacon() -> Beacon {
        Beacon {
            name: "nao-21".into(),
            link_port: 47800,
            software: "agent 0.1.0".into(),
            sequence: 7,
            sent_unix_ms: 1_800_000_000_000,
        }
    }

    #[test]
    fn a_signed_beacon_verifies_with_its_agents_fingerprint() {
        let agent = Identity::generate(Role::Agent).unwrap();
        let bytes = beacon().sign(&agent).unwrap();
        assert!(bytes.len() <= MAX_SIZE, "{} bytes", bytes.len());
        let verified = Beacon::verify(&bytes).unwrap();
        assert_eq!(verified.fingerprint, agent.fingerprint());
        assert_eq!(verified.beacon, beacon());
    }

    #[test]
    fn another_key_cannot_speak_for_a_paired_robot() {
        let paired = Identity::generate(Role::Agent).unwrap();
        let impostor = Identity::generate(Role::Agent).unwrap();
        // The impostor puts the paired robot's certificate in front of its own signature.
        let genuine = beacon().sign(&paired).unwrap();
        let forged_tail = beacon().sign(&impostor).unwrap();
        let paired_cert_len = usize::from(u16::from_le_bytes([genuine[5], genuine[6]]));
        let impostor_cert_len = usize::from(u16::from_le_bytes([forged_tail[5], forged_tail[6]]));
        let mut forged = genuine[..7 + paired_cert_len].to_vec();
        forged.extend_from_slice(&forged_tail[7 + impostor_cert_len..]);
        match Beacon::verify(&forged) {
            Err(BeaconError::BadSignature { fingerprint, .. }) => {
                assert_eq!(fingerprint, paired.fingerprint())
            }
            other => panic!("a forged beacon was accepted: {other:?}"),
        }
        // A changed body breaks the signature too.
        let mut changed = genuine.clone();
        let body_at = 7 + paired_cert_len + 2;
        changed[body_at + 1] ^= 1;
        assert!(matches!(
            Beacon::verify(&changed),
            Err(BeaconError::BadSignature { .. })
        ));
    }

    #[test]
    fn garbage_is_refused_without_panicking() {
        let agent = Identity::generate(Role::Agent).unwrap();
        let bytes = beacon().sign(&agent).unwrap();
        for cut in 0..bytes.len() {
            assert!(Beacon::verify(&bytes[..cut]).is_err(), "cut at {cut}");
        }
        assert!(Beacon::verify(b"hello").is_err());
        assert!(Beacon::verify(&vec![0xff; 2000]).is_err());
    }
}
