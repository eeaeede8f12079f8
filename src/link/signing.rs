//! MAVLink 2 message signing keys (`--signing-key FILE`).
//!
//! A key file holds either exactly 32 raw bytes (the key itself), or otherwise a passphrase:
//! UTF-8 text, trimmed of surrounding white space, hashed with SHA-256 into the key, as
//! MAVProxy's `signing setup PASSPHRASE` does. (A passphrase of exactly 32 bytes therefore needs
//! its trailing newline in the file, which editors add anyway.) With a key, everything mavplan
//! sends is signed and every unsigned or wrongly signed message received is dropped, so a vehicle
//! with another key is simply not heard.

use std::path::Path;

use mavlink::SigningConfig;
use sha2::{Digest, Sha256};

use super::error::LinkError;

/// The signing key for `passphrase` (SHA-256 of its UTF-8 bytes, as MAVProxy makes it).
pub fn key_from_passphrase(passphrase: &str) -> [u8; 32] {
    Sha256::digest(passphrase.as_bytes()).into()
}

/// Read a key file: 32 raw bytes, or a passphrase (see the module documentation).
pub fn load_signing_key(path: &Path) -> Result<[u8; 32], LinkError> {
    let bad = |detail: String| LinkError::SigningKey {
        path: path.to_path_buf(),
        detail,
    };
    let bytes = std::fs::read(path).map_err(|e| bad(format!("cannot read it: {e}")))?;
    key_from_file_bytes(&bytes).map_err(bad)
}

/// The key a key file's contents stand for.
pub fn key_from_file_bytes(bytes: &[u8]) -> Result<[u8; 32], String> {
    if let Ok(raw) = <[u8; 32]>::try_from(bytes) {
        return Ok(raw);
    }
    let text = std::str::from_utf8(bytes).map_err(|_| {
        format!(
            "it is neither 32 raw key bytes ({} bytes) nor UTF-8 passphrase text",
            bytes.len()
        )
    })?;
    let passphrase = text.trim();
    if passphrase.is_empty() {
        return Err("it is empty: write a passphrase in it, or 32 raw key bytes".to_string());
    }
    Ok(key_from_passphrase(passphrase))
}

/// The crate's signing configuration for `key`: sign everything sent, accept only signed.
pub(crate) fn config(key: [u8; 32]) -> SigningConfig {
    SigningConfig::new(key, 0, true, false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passphrase_hashes_like_mavproxy() {
        // python3 -c "import hashlib; print(hashlib.sha256(b'mavplan test').hexdigest())"
        let key = key_from_passphrase("mavplan test");
        let hex: String = key.iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(
            hex,
            "8d45de69abdf28b690fc5ce8a426fd6abb547791d57d1dcc970debb50b7e0589"
        );
    }

    #[test]
    fn file_is_raw_key_or_trimmed_passphrase() {
        let raw: Vec<u8> = (0u8..32).collect();
        assert_eq!(key_from_file_bytes(&raw).unwrap().to_vec(), raw);
        assert_eq!(
            key_from_file_bytes(b"  mavplan test\n").unwrap(),
            key_from_passphrase("mavplan test")
        );
        assert!(key_from_file_bytes(b" \n").unwrap_err().contains("empty"));
        assert!(key_from_file_bytes(&[0xff; 7])
            .unwrap_err()
            .contains("neither"));
    }

    #[test]
    fn missing_file_names_the_path() {
        let err = load_signing_key(Path::new("/nonexistent/key")).unwrap_err();
        assert!(err.to_string().contains("/nonexistent/key"));
    }
}
