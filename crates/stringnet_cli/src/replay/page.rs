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

/// JSON text safe inside an HTML `<script>` element: `<`, `>`, `&`, U+2028 and U+2029 escaped.
/// The text between them is copied in runs, and blocks of bytes holding none of their first
/// bytes are passed over whole (the data is mostly digits and commas).
pub fn json_for_script(json: &str) -> String {
    /// Bytes per block tested at once.
    const BLOCK: usize = 16;
    // `<`, `>` and `&` are bytes that occur inside no other character; U+2028 and U+2029 begin
    // with 0xE2, as other characters do (those are copied unchanged).
    let may_start_escape = |b: u8| matches!(b, b'<' | b'>' | b'&' | 0xE2);
    let bytes = json.as_bytes();
    let mut out = String::with_capacity(json.len() + json.len() / 64);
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
        out.push_str(&json[from..at]);
        out.push_str(escape);
        at += if bytes[at] == 0xE2 { '\u{2028}'.len_utf8() } else { 1 };
        from = at;
    }
    out.push_str(&json[from..]);
    out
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
    let json = serde_json::to_string(data).context("serialising the replay data")?;
    let title = html_text(&format!("{}: {} (stringnet replay)", data.name, data.outcome));
    // Placeholders are located in the template itself, never in inserted text, so a scenario
    // named `{{CSS}}` stays a name.
    let mut parts = Vec::new();
    for (key, value) in [
        ("{{TITLE}}", title),
        ("{{THREE_VERSION}}", html_text(THREE_VERSION.trim())),
        ("{{CSS}}", CSS.to_owned()),
        ("{{THREE}}", THREE_JS.to_owned()),
        ("{{SCRIPT}}", SCRIPT.to_owned()),
        ("{{DATA}}", json_for_script(&json)),
    ] {
        let at = TEMPLATE.find(key).with_context(|| format!("page template lacks {key}"))?;
        parts.push((at, key.len(), value));
    }
    parts.sort_by_key(|p| p.0);
    let mut page = String::with_capacity(TEMPLATE.len() + parts.iter().map(|p| p.2.len()).sum::<usize>());
    let mut from = 0;
    for (at, len, value) in parts {
        page.push_str(&TEMPLATE[from..at]);
        page.push_str(&value);
        from = at + len;
    }
    page.push_str(&TEMPLATE[from..]);
    Ok(page)
}

#[cfg(test)]
mod tests {
    use super::*;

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
