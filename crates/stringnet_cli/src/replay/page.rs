//! Assembles the self-contained `replay.html`: the page's HTML, CSS and script and the vendored
//! three.js bundle are embedded at build time, and the run's data is embedded as JSON that cannot
//! end its `<script>` element (every `<`, `>`, `&`, U+2028 and U+2029 is written as a four-hex-digit `\u`
//! escape, which JSON reads back as the same character).

use super::run_files::ReplayData;
use anyhow::{Context, Result};

/// The vendored three.js bundle (defines the global `THREE`, with `THREE.OrbitControls`); see
/// `scripts/vendor_three.sh`.
const THREE_JS: &str = include_str!("../../assets/three/three.min.js");
/// The vendored bundle's version line.
const THREE_VERSION: &str = include_str!("../../assets/three/VERSION");
/// The page skeleton; `{{TITLE}}`, `{{CSS}}`, `{{DATA}}`, `{{THREE}}`, `{{SCRIPT}}` and
/// `{{THREE_VERSION}}` are filled in.
const TEMPLATE: &str = include_str!("page.html");
/// The page's style sheet.
const CSS: &str = include_str!("page.css");
/// The page's script (reads the data, draws with three.js).
const SCRIPT: &str = include_str!("page.js");

/// Hands `emit` JSON text safe inside an HTML `<script>` element (`<`, `>`, `&`, U+2028 and
/// U+2029 escaped) piece by piece: runs of `json` and escapes. The runs are found by passing
/// over 16-byte blocks that hold none of the escaped characters' first bytes (the data is mostly
/// digits and commas).
fn script_safe_pieces(json: &str, mut emit: impl FnMut(&str) -> std::io::Result<()>) -> std::io::Result<()> {
    /// Bytes per block tested at once.
    const BLOCK: usize = 16;
    // `<`, `>` and `&` are bytes that occur inside no other character; U+2028 and U+2029 begin
    // with 0xE2, as other characters do (those are copied unchanged).
    let may_start_escape = |b: u8| matches!(b, b'<' | b'>' | b'&' | 0xE2);
    let bytes = json.as_bytes();
    let (mut from, mut at) = (0, 0);
    while at < bytes.len() {
        if let Some(block) = bytes.get(at..at + BLOCK)
            && !block.iter().fold(false, |hit, &b| hit | may_start_escape(b))
        {
            at += BLOCK;
            continue;
        }
        let escape = match bytes[at] {
            b'<' => "\\u003c",
            b'>' => "\\u003e",
            b'&' => "\\u0026",
            0xE2 if json[at..].starts_with('\u{2028}') => "\\u2028",
            0xE2 if json[at..].starts_with('\u{2029}') => "\\u2029",
            _ => {
                at += 1;
                continue;
            }
        };
        emit(&json[from..at])?;
        emit(escape)?;
        at += if bytes[at] == 0xE2 { '\u{2028}'.len_utf8() } else { 1 };
        from = at;
    }
    emit(&json[from..])
}

/// Text safe inside HTML element content or a quoted attribute.
pub fn html_text(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The page for `data`.
pub fn render_page(data: &ReplayData) -> Result<String> {
    let mut page = Vec::new();
    write_page(data, &mut page)?;
    // Every part is a `&str`, escapes are ASCII.
    String::from_utf8(page).context("the page is not UTF-8")
}

/// Writes the page for `data` to `out`, part by part (the page is never assembled in memory).
pub fn write_page(data: &ReplayData, out: &mut impl std::io::Write) -> Result<()> {
    let json = serde_json::to_string(data).context("serialising the replay data")?;
    let title = html_text(&format!("{}: {} (stringnet replay)", data.name, data.outcome));
    let three_version = html_text(THREE_VERSION.trim());
    // Placeholders are located in the template itself, never in inserted text, so a scenario
    // named `{{CSS}}` stays a name. The data is the one part written escaped.
    let mut parts = Vec::new();
    for (key, value, escaped) in [
        ("{{TITLE}}", title.as_str(), false),
        ("{{THREE_VERSION}}", three_version.as_str(), false),
        ("{{CSS}}", CSS, false),
        ("{{THREE}}", THREE_JS, false),
        ("{{SCRIPT}}", SCRIPT, false),
        ("{{DATA}}", json.as_str(), true),
    ] {
        let at = TEMPLATE.find(key).with_context(|| format!("page template lacks {key}"))?;
        parts.push((at, key.len(), value, escaped));
    }
    parts.sort_by_key(|p| p.0);
    let mut from = 0;
    let mut write = |text: &str| out.write_all(text.as_bytes());
    for (at, len, value, escaped) in parts {
        write(&TEMPLATE[from..at]).context("writing the page")?;
        if escaped {
            script_safe_pieces(value, &mut write).context("writing the page")?;
        } else {
            write(value).context("writing the page")?;
        }
        from = at + len;
    }
    write(&TEMPLATE[from..]).context("writing the page")?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The escaped text of `json` as one string.
    fn json_for_script(json: &str) -> String {
        let mut out = String::new();
        script_safe_pieces(json, |piece| {
            out.push_str(piece);
            Ok(())
        })
        .unwrap();
        out
    }

    #[test]
    fn embedded_json_cannot_close_the_script_and_reads_back_unchanged() {
        let name = "</script><script>alert(1)</script> & \u{2028}\u{2029}";
        let json = serde_json::to_string(&serde_json::json!({ "name": name })).unwrap();
        let safe = json_for_script(&json);
        for bad in ["<", ">", "&", "\u{2028}", "\u{2029}"] {
            assert!(!safe.contains(bad), "{safe} contains {bad:?}");
        }
        let back: serde_json::Value = serde_json::from_str(&safe).unwrap();
        assert_eq!(back["name"], name);
    }

    #[test]
    fn escapes_exactly_the_five_characters_and_keeps_the_rest() {
        let text = "a<b>c&d\u{2028}e\u{2029}f → € \u{2027}\u{202A}";
        assert_eq!(json_for_script(text), "a\\u003cb\\u003ec\\u0026d\\u2028e\\u2029f → € \u{2027}\u{202A}");
        assert_eq!(json_for_script("plain [1,2,3]"), "plain [1,2,3]");
        // Characters to escape at every offset of the 16-byte blocks, among multi-byte ones.
        let long = format!("{}&{}\u{2029}é{}<", "0123456789".repeat(3), "é".repeat(9), "→".repeat(7));
        for skip in 0..20 {
            let text: String = long.chars().skip(skip).collect();
            let oracle = text.replace('<', "\\u003c").replace('&', "\\u0026").replace('\u{2029}', "\\u2029");
            assert_eq!(json_for_script(&text), oracle, "{text}");
        }
    }

    #[test]
    fn vendored_parts_cannot_end_their_script_element() {
        for (what, text) in [("three.min.js", THREE_JS), ("page.js", SCRIPT)] {
            let lower = text.to_ascii_lowercase();
            assert!(!lower.contains("</script") && !lower.contains("<!--"), "{what}");
        }
        assert!(THREE_JS.contains("OrbitControls"), "the bundle lacks OrbitControls");
    }

    #[test]
    fn template_has_each_placeholder_once_and_no_external_script() {
        for key in ["{{TITLE}}", "{{THREE_VERSION}}", "{{CSS}}", "{{THREE}}", "{{SCRIPT}}", "{{DATA}}"] {
            assert_eq!(TEMPLATE.matches(key).count(), 1, "{key}");
        }
        assert!(!TEMPLATE.contains("src="), "the page must not load anything");
    }
}
