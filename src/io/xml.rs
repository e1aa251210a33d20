//! The one XML escaper, for text and attribute values of every XML soller writes (3MF model,
//! SVG figures and cut files, the report's SVG plots).

/// Escapes `&`, `<`, `>`, `"` and `'` so that `s` is safe as XML text and as an attribute
/// value in either quote style.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup_and_both_quotes() {
        assert_eq!(
            escape("a<b & \"c\" 'd'>"),
            "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;"
        );
        assert_eq!(escape("Söller 1.6 mm"), "Söller 1.6 mm");
    }
}
