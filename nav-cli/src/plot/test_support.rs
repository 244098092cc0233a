//! Helpers of the plot tests: parse the SVG as XML and look into it.

/// Parses `svg`; panics (test failure) when it is not well-formed XML.
pub fn parse(svg: &str) -> roxmltree::Document<'_> {
    match roxmltree::Document::parse(svg) {
        Ok(doc) => doc,
        Err(e) => panic!("SVG is not well-formed: {e}"),
    }
}

/// The text content of every `<text>` element.
pub fn text_nodes(doc: &roxmltree::Document<'_>) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

/// The number of elements named `tag`.
pub fn count(doc: &roxmltree::Document<'_>, tag: &str) -> usize {
    doc.descendants().filter(|n| n.has_tag_name(tag)).count()
}
