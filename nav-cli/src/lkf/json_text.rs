//! Reading JSON text that may contain the non-standard tokens `NaN`, `Infinity` and
//! `-Infinity`.
//!
//! Python's `json.dumps` writes these tokens by default, and strict JSON parsers reject them
//! with a bare syntax error. To report such a value as "not finite" at its key and element
//! instead, the tokens are quoted before parsing (outside string literals only) and the
//! number reader recognizes the quoted forms (see [`non_finite`]).

use std::borrow::Cow;

/// The tokens that are quoted, longest first.
const TOKENS: [&str; 3] = ["-Infinity", "Infinity", "NaN"];

/// Returns `text` with every bare `NaN`, `Infinity` and `-Infinity` token wrapped in quotes.
pub fn quote_non_finite(text: &str) -> Cow<'_, str> {
    if !TOKENS.iter().any(|t| text.contains(t)) {
        return Cow::Borrowed(text);
    }
    let bytes = text.as_bytes();
    let mut out = String::with_capacity(text.len() + 16);
    let (mut in_string, mut escaped) = (false, false);
    let (mut copied, mut i) = (0, 0);
    while i < bytes.len() {
        let c = bytes[i];
        if in_string {
            match (escaped, c) {
                (true, _) => escaped = false,
                (false, b'\\') => escaped = true,
                (false, b'"') => in_string = false,
                _ => {}
            }
            i += 1;
            continue;
        }
        if c == b'"' {
            in_string = true;
            i += 1;
            continue;
        }
        let boundary_before = i == 0 || !bytes[i - 1].is_ascii_alphanumeric();
        let token = TOKENS.iter().find(|t| {
            let end = i + t.len();
            boundary_before
                && text[i..].starts_with(**t)
                && (end == bytes.len() || !bytes[end].is_ascii_alphanumeric())
        });
        if let Some(t) = token {
            out.push_str(&text[copied..i]);
            out.push('"');
            out.push_str(t);
            out.push('"');
            i += t.len();
            copied = i;
        } else {
            i += 1;
        }
    }
    out.push_str(&text[copied..]);
    Cow::Owned(out)
}

/// The value of a quoted non-finite token, if `s` is one.
pub fn non_finite(s: &str) -> Option<f64> {
    match s {
        "NaN" => Some(f64::NAN),
        "Infinity" => Some(f64::INFINITY),
        "-Infinity" => Some(f64::NEG_INFINITY),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quotes_bare_tokens_only() {
        let text = r#"{"a": [NaN, -Infinity, Infinity, 1.5], "NaN": "x NaN \" NaN", "b": NaNa}"#;
        let want =
            r#"{"a": ["NaN", "-Infinity", "Infinity", 1.5], "NaN": "x NaN \" NaN", "b": NaNa}"#;
        assert_eq!(quote_non_finite(text), want);
        assert!(matches!(quote_non_finite("[1, 2]"), Cow::Borrowed(_)));
        assert!(non_finite("NaN").is_some_and(f64::is_nan));
        assert_eq!(non_finite("-Infinity"), Some(f64::NEG_INFINITY));
        assert_eq!(non_finite("nan"), None);
    }
}
