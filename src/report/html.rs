//! The report's Markdown as one self-contained HTML page.

use std::path::Path;

use base64::Engine as _;

/// The report's Markdown as a self-contained HTML page (pulldown-cmark, with tables), its images
/// embedded as data URIs.
pub(super) fn html(md: &str, dir: &Path) -> String {
    use pulldown_cmark::{Event, Options, Parser, Tag};
    let events = Parser::new_ext(md, Options::ENABLE_TABLES).map(|event| match event {
        Event::Start(Tag::Image {
            link_type,
            dest_url,
            title,
            id,
        }) => Event::Start(Tag::Image {
            link_type,
            dest_url: data_uri(dir, &dest_url).map_or(dest_url, Into::into),
            title,
            id,
        }),
        other => other,
    });
    let mut body = String::new();
    pulldown_cmark::html::push_html(&mut body, events);
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>symdyn report</title>\n\
         <style>body{{font-family:sans-serif;max-width:1100px;margin:auto}} img{{max-width:100%}} \
         table{{border-collapse:collapse;font-size:90%}} th,td{{border:1px solid #999;padding:4px}}</style>\n\
         </head>\n<body>\n{body}</body></html>\n"
    )
}

/// A figure of the report folder as a data URI, if it is there.
fn data_uri(dir: &Path, file: &str) -> Option<String> {
    let mime = if file.ends_with(".gif") {
        "image/gif"
    } else {
        "image/png"
    };
    let bytes = std::fs::read(dir.join(file)).ok()?;
    let data = base64::engine::general_purpose::STANDARD.encode(bytes);
    Some(format!("data:{mime};base64,{data}"))
}
