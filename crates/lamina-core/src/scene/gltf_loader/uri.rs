//! Buffer and image URIs: `data:` URIs (base64), relative and `file:` paths, parsed with
//! errors instead of panics.

use std::borrow::Cow;
use std::path::PathBuf;

/// Where a glTF URI points.
pub(super) enum Uri<'a> {
    /// `data:[<media type>];base64,<payload>`.
    Data {
        /// The media type, when one is given.
        mime: Option<&'a str>,
        /// The base64 text.
        payload: &'a str,
    },
    /// A file: relative (to the glTF's folder, %-escapes decoded) or `file:` absolute.
    File(PathBuf),
}

impl<'a> Uri<'a> {
    /// Parses a buffer or image URI as the `gltf` crate does, but with errors instead of panics.
    pub(super) fn parse(uri: &'a str) -> std::result::Result<Self, String> {
        if let Some(rest) = uri.strip_prefix("data:") {
            let Some((mime, payload)) = rest.split_once(";base64,") else {
                return Err(format!(
                    "the data: URI '{}' is not base64 (only ';base64,' data URIs are supported)",
                    truncated(uri)
                ));
            };
            let mime = (!mime.is_empty()).then_some(mime);
            return Ok(Self::Data { mime, payload });
        }
        if let Some(rest) = uri
            .strip_prefix("file://")
            .or_else(|| uri.strip_prefix("file:"))
        {
            return Ok(Self::File(PathBuf::from(rest)));
        }
        if uri.contains(':') {
            return Err(format!(
                "the URI scheme of '{}' is not supported (only data: and files)",
                truncated(uri)
            ));
        }
        Ok(Self::File(PathBuf::from(percent_decode(uri)?)))
    }
}

/// The first 64 characters of `text`, for messages.
pub(super) fn truncated(text: &str) -> Cow<'_, str> {
    match text.char_indices().nth(64) {
        Some((at, _)) => Cow::Owned(format!("{}...", &text[..at])),
        None => Cow::Borrowed(text),
    }
}

/// Decodes `%XX` escapes (others are kept as they are); the result must be UTF-8.
pub(super) fn percent_decode(uri: &str) -> std::result::Result<String, String> {
    let hex = |b: u8| char::from(b).to_digit(16);
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while let Some(&b) = bytes.get(i) {
        if b == b'%' {
            let high = bytes.get(i + 1).copied().and_then(hex);
            let low = bytes.get(i + 2).copied().and_then(hex);
            if let (Some(high), Some(low)) = (high, low) {
                // Two hex digits: at most 0xff.
                out.push((high * 16 + low) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b);
        i += 1;
    }
    String::from_utf8(out).map_err(|_| {
        format!(
            "the URI '{}' is not UTF-8 once its %-escapes are decoded",
            truncated(uri)
        )
    })
}

/// The most bytes a base64 payload of this length can decode to.
pub(super) fn base64_capacity(payload: &str) -> usize {
    payload.len() / 4 * 3 + 2
}

/// Decodes standard base64 (RFC 4648 alphabet; `=` padding optional, only at the end).
pub(super) fn base64_decode(payload: &str) -> std::result::Result<Vec<u8>, String> {
    let value = |c: u8| -> Option<u32> {
        match c {
            b'A'..=b'Z' => Some(u32::from(c - b'A')),
            b'a'..=b'z' => Some(u32::from(c - b'a') + 26),
            b'0'..=b'9' => Some(u32::from(c - b'0') + 52),
            b'+' => Some(62),
            b'/' => Some(63),
            _ => None,
        }
    };
    let text = payload.trim_end_matches('=');
    if payload.len() - text.len() > 2 {
        return Err("invalid base64: too much '=' padding".into());
    }
    let mut out = Vec::with_capacity(base64_capacity(text));
    let (mut acc, mut bits) = (0u32, 0u32);
    for (at, c) in text.bytes().enumerate() {
        let v = value(c).ok_or_else(|| {
            format!("invalid base64: byte {at} of the payload ({c:#04x}) is not in the alphabet")
        })?;
        acc = (acc << 6) | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    if bits == 6 {
        return Err("invalid base64: the payload ends with a lone character".into());
    }
    Ok(out)
}
