//! Access tokens: what a token may do ([`Scope`]), how one is made, how its
//! secret is kept (only a salted hash is stored) and checked, and the web
//! session and CSRF values derived from a token. Shared by `swayid token`
//! (which makes and revokes tokens) and `swayid serve --auth tokens` (which
//! checks them); the store keeps tokens as opaque text.
//!
//! A token reads `swayid_<id>_<secret>`: the id (64 random bits, 16 hex
//! digits) is public, names the token in `created_by_token` and in logs and
//! finds its stored hash; the secret is 256 random bits (64 hex digits)
//! from the operating system's generator. What is stored is
//! HMAC-SHA-256(salt, secret) with a random 128-bit salt per token. A slow
//! password hash (argon2, bcrypt) buys nothing here: it protects guessable
//! secrets, and a 256-bit random secret cannot be guessed from its hash at
//! any hashing speed, while a slow hash would cost tens of milliseconds of
//! CPU on every request and make every unauthenticated request a cheap way
//! to load the server. The comparison is constant-time (`hmac`'s
//! `verify_slice`).

use hmac::{Hmac, KeyInit, Mac};
use sha2::Sha256;
use std::fmt;

type HmacSha256 = Hmac<Sha256>;

/// The prefix of every token, so that one found in a log or a repository is
/// recognisable.
pub const TOKEN_PREFIX: &str = "swayid_";

/// Random bytes of a token's id, secret and salt.
const ID_BYTES: usize = 8;
const SECRET_BYTES: usize = 32;
const SALT_BYTES: usize = 16;

/// Longest label a token may carry, in characters (as recording labels).
pub const MAX_TOKEN_LABEL_CHARS: usize = swayid_core::limits::MAX_LABEL_CHARS;

/// What a token may do; each scope includes the ones below it
/// (admin ⊃ write ⊃ read).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Scope {
    /// Read everything (GET, and `/metrics`).
    Read,
    /// Also create recordings, groups, fits and simulations (POST).
    Write,
    /// Also delete (DELETE).
    Admin,
}

impl Scope {
    pub const NAMES: [&'static str; 3] = ["read", "write", "admin"];

    pub fn name(self) -> &'static str {
        match self {
            Scope::Read => "read",
            Scope::Write => "write",
            Scope::Admin => "admin",
        }
    }

    pub fn parse(name: &str) -> Option<Scope> {
        match name {
            "read" => Some(Scope::Read),
            "write" => Some(Scope::Write),
            "admin" => Some(Scope::Admin),
            _ => None,
        }
    }

    /// Whether a token of this scope may do what `needed` allows.
    pub fn allows(self, needed: Scope) -> bool {
        self >= needed
    }
}

impl fmt::Display for Scope {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The operating system's random generator failed.
#[derive(Debug, thiserror::Error)]
#[error("the operating system's random number generator failed: {0}")]
pub struct RandomError(String);

fn random_hex(bytes: usize) -> Result<String, RandomError> {
    let mut buffer = vec![0u8; bytes];
    getrandom::fill(&mut buffer).map_err(|e| RandomError(e.to_string()))?;
    Ok(hex(&buffer))
}

/// 128 random bits as hex: the login form's CSRF nonce.
pub fn nonce() -> Result<String, RandomError> {
    random_hex(16)
}

pub fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write;
    let mut text = String::with_capacity(bytes.len() * 2);
    for byte in bytes {
        // Writing to a String cannot fail.
        let _ = write!(text, "{byte:02x}");
    }
    text
}

fn unhex(text: &str) -> Option<Vec<u8>> {
    if text.len() % 2 != 0 || !text.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    (0..text.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&text[i..i + 2], 16).ok())
        .collect()
}

/// A new token: the text handed to its owner once, and what is stored.
pub struct NewSecret {
    /// `swayid_<id>_<secret>`: shown once, never stored.
    pub token: String,
    pub id: String,
    /// Hex salt and hex HMAC-SHA-256(salt, secret), for the store.
    pub salt: String,
    pub hash: String,
}

/// Makes a new token.
pub fn new_token() -> Result<NewSecret, RandomError> {
    let id = random_hex(ID_BYTES)?;
    let secret = random_hex(SECRET_BYTES)?;
    let salt = random_hex(SALT_BYTES)?;
    let hash = hex(&secret_mac(&salt, &secret).finalize().into_bytes());
    Ok(NewSecret {
        token: format!("{TOKEN_PREFIX}{id}_{secret}"),
        id,
        salt,
        hash,
    })
}

fn keyed(key: &[u8]) -> HmacSha256 {
    // HMAC takes keys of any length.
    <HmacSha256 as KeyInit>::new_from_slice(key).unwrap_or_else(|_| unreachable!())
}

fn secret_mac(salt: &str, secret: &str) -> HmacSha256 {
    let mut mac = keyed(salt.as_bytes());
    mac.update(secret.as_bytes());
    mac
}

/// The (id, secret) of a token's text, if it has the token's form.
pub fn split_token(token: &str) -> Option<(&str, &str)> {
    let rest = token.strip_prefix(TOKEN_PREFIX)?;
    let (id, secret) = rest.split_once('_')?;
    let hex_of = |s: &str, bytes: usize| {
        s.len() == bytes * 2 && s.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f'))
    };
    (hex_of(id, ID_BYTES) && hex_of(secret, SECRET_BYTES)).then_some((id, secret))
}

/// Whether `secret` is the one whose salted hash was stored (constant-time).
pub fn secret_matches(salt: &str, hash: &str, secret: &str) -> bool {
    match unhex(hash) {
        Some(expected) => secret_mac(salt, secret).verify_slice(&expected).is_ok(),
        None => false,
    }
}

/// MAC of `message` keyed by a token's stored hash. The hash never leaves
/// the server(s) and dies with the token's revocation, so values signed
/// with it (web sessions, CSRF tokens) need no key of their own, are the
/// same on every instance sharing the database, and stop working when the
/// token is revoked.
fn token_mac(stored_hash: &str, message: &str) -> HmacSha256 {
    let mut mac = keyed(stored_hash.as_bytes());
    mac.update(message.as_bytes());
    mac
}

/// The value of a web session cookie for a token: `<id>.<expires>.<nonce>.<mac>`
/// (expires in Unix seconds).
pub fn session_cookie(
    token_id: &str,
    stored_hash: &str,
    expires_unix_s: u64,
) -> Result<String, RandomError> {
    let nonce = random_hex(16)?;
    let message = format!("session.{token_id}.{expires_unix_s}.{nonce}");
    let mac = hex(&token_mac(stored_hash, &message).finalize().into_bytes());
    Ok(format!("{token_id}.{expires_unix_s}.{nonce}.{mac}"))
}

/// A session cookie's parts, before its MAC is checked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SessionCookie<'a> {
    pub token_id: &'a str,
    pub expires_unix_s: u64,
    nonce: &'a str,
    mac: &'a str,
}

impl<'a> SessionCookie<'a> {
    pub fn parse(value: &'a str) -> Option<SessionCookie<'a>> {
        let mut parts = value.split('.');
        let (token_id, expires, nonce, mac) =
            (parts.next()?, parts.next()?, parts.next()?, parts.next()?);
        if parts.next().is_some() {
            return None;
        }
        Some(SessionCookie {
            token_id,
            expires_unix_s: expires.parse().ok()?,
            nonce,
            mac,
        })
    }

    /// Whether the cookie was made by [`session_cookie`] for this token.
    pub fn verify(&self, stored_hash: &str) -> bool {
        let message = format!(
            "session.{}.{}.{}",
            self.token_id, self.expires_unix_s, self.nonce
        );
        match unhex(self.mac) {
            Some(mac) => token_mac(stored_hash, &message).verify_slice(&mac).is_ok(),
            None => false,
        }
    }

    /// The CSRF token of this session: every form of the web pages carries
    /// it and every form submission is checked against it.
    pub fn csrf(&self, stored_hash: &str) -> String {
        let message = format!("csrf.{}.{}", self.token_id, self.nonce);
        hex(&token_mac(stored_hash, &message).finalize().into_bytes())
    }

    /// Whether `given` is this session's CSRF token (constant-time).
    pub fn csrf_matches(&self, stored_hash: &str, given: &str) -> bool {
        let message = format!("csrf.{}.{}", self.token_id, self.nonce);
        match unhex(given) {
            Some(mac) => token_mac(stored_hash, &message).verify_slice(&mac).is_ok(),
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_token_verifies_and_a_changed_one_does_not() {
        let new = new_token().unwrap();
        let (id, secret) = split_token(&new.token).unwrap();
        assert_eq!(id, new.id);
        assert_eq!((id.len(), secret.len()), (16, 64));
        assert!(secret_matches(&new.salt, &new.hash, secret));
        let mut other = secret.to_string();
        other.replace_range(0..1, if secret.starts_with('0') { "1" } else { "0" });
        assert!(!secret_matches(&new.salt, &new.hash, &other));
        // The stored hash is HMAC-SHA-256 keyed by the salt: RFC 4231's
        // test case 2 pins the construction.
        let mac = secret_mac("Jefe", "what do ya want for nothing?");
        assert_eq!(
            hex(&mac.finalize().into_bytes()),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843"
        );
    }

    #[test]
    fn scopes_nest() {
        assert!(Scope::Admin.allows(Scope::Write) && Scope::Write.allows(Scope::Read));
        assert!(!Scope::Read.allows(Scope::Write) && !Scope::Write.allows(Scope::Admin));
        for name in Scope::NAMES {
            assert_eq!(Scope::parse(name).unwrap().name(), name);
        }
    }

    #[test]
    fn sessions_and_csrf_are_bound_to_the_token() {
        let cookie = session_cookie("0123456789abcdef", "aa", 2_000_000_000).unwrap();
        let parsed = SessionCookie::parse(&cookie).unwrap();
        assert_eq!(parsed.expires_unix_s, 2_000_000_000);
        assert!(parsed.verify("aa"));
        assert!(!parsed.verify("ab"));
        let longer = cookie.replace(".2000000000.", ".2000000001.");
        assert!(!SessionCookie::parse(&longer).unwrap().verify("aa"));
        let csrf = parsed.csrf("aa");
        assert!(parsed.csrf_matches("aa", &csrf));
        assert!(!parsed.csrf_matches("ab", &csrf));
        assert!(!parsed.csrf_matches("aa", "00"));
    }
}
