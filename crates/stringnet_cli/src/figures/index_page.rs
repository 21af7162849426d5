//! The `index.html` of `figures --all`: every figure with its title and a link to its data.

use crate::replay::page::html_text;

/// One figure of the folder.
#[derive(Debug, Clone)]
pub struct IndexEntry {
    /// The PNG's file name.
    pub png: String,
    /// The data CSV's file name.
    pub csv: String,
    /// The caption.
    pub caption: String,
}

/// The page showing `entries` in order.
pub fn index_html(entries: &[IndexEntry]) -> String {
    let mut page = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>stringnet figures</title>\n<style>body{font:15px system-ui,sans-serif;max-width:1400px;\
         margin:1em auto;padding:0 1em}img{max-width:100%;border:1px solid #ccc}figure{margin:2em 0}\
         </style>\n</head>\n<body>\n<h1>stringnet: the paper's figures</h1>\n",
    );
    for e in entries {
        let (png, csv, caption) = (html_text(&e.png), html_text(&e.csv), html_text(&e.caption));
        page.push_str(&format!(
            "<figure>\n<img src=\"{png}\" alt=\"{caption}\">\n<figcaption>{caption} \
             (<a href=\"{csv}\">data: {csv}</a>)</figcaption>\n</figure>\n"
        ));
    }
    page.push_str("</body>\n</html>\n");
    page
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_links_every_figure_and_its_data() {
        let e = IndexEntry { png: "a.png".into(), csv: "a.csv".into(), caption: "Fig. <1>".into() };
        let page = index_html(&[e]);
        assert!(page.contains("<img src=\"a.png\"") && page.contains("href=\"a.csv\""));
        assert!(page.contains("Fig. &lt;1&gt;"));
    }
}
