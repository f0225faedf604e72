//! XML escaping of text and attribute values.

/// `text` made safe as XML character data and as a double- or single-quoted attribute value:
/// `<`, `>`, `&`, `"` and `'` become entities, and the control characters XML 1.0 forbids
/// (all below U+0020 but tab, newline and carriage return) are dropped.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            '\t' | '\n' | '\r' => out.push(c),
            c if c < ' ' => {}
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::escape;

    #[test]
    fn markup_characters_become_entities() {
        assert_eq!(escape(r#"a < b && c > "d" 'e'"#), "a &lt; b &amp;&amp; c &gt; &quot;d&quot; &#39;e&#39;");
    }

    #[test]
    fn plain_and_unicode_text_is_unchanged() {
        assert_eq!(escape("angle 35.5° ± 0.3°, −X flank"), "angle 35.5° ± 0.3°, −X flank");
    }

    #[test]
    fn forbidden_control_characters_are_dropped() {
        assert_eq!(escape("a\u{0}b\u{1b}c\td\ne"), "abc\td\ne");
    }
}
