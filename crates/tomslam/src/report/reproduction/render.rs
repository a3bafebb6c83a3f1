//! The renderers of a [`Block`] list: Markdown, and self-contained HTML with the figures
//! inlined (SVG, or PNG in base64).

use super::Block;
use std::fmt::Write as _;
use std::path::Path;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn md_inline_to_html(s: &str) -> String {
    // Only **bold** is used in the blocks.
    let e = escape(s);
    let mut out = String::new();
    for (i, part) in e.split("**").enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<strong>{part}</strong>");
        } else {
            out.push_str(part);
        }
    }
    out
}

/// Renders the blocks as Markdown; figures link to `<stem>.png`.
pub fn to_markdown(blocks: &[Block]) -> String {
    let mut s = String::new();
    for b in blocks {
        match b {
            Block::Heading(l, t) => {
                let _ = writeln!(s, "{} {t}\n", "#".repeat(*l as usize));
            }
            Block::Para(t) => {
                let _ = writeln!(s, "{t}\n");
            }
            Block::List(items) => {
                for i in items {
                    let _ = writeln!(s, "- {i}");
                }
                s.push('\n');
            }
            Block::Table(h, rows) => {
                let _ = writeln!(s, "| {} |", h.join(" | "));
                let _ = writeln!(s, "|{}|", vec!["---"; h.len()].join("|"));
                for r in rows {
                    let _ = writeln!(s, "| {} |", r.join(" | ").replace('\n', " "));
                }
                s.push('\n');
            }
            Block::Figure(stem, caption) => {
                let _ = writeln!(s, "![{stem}]({stem}.png)\n\n*{caption}*\n");
            }
        }
    }
    s
}

/// Renders the blocks as one self-contained HTML page; `svg(stem)` gives each figure's inline
/// HTML (its SVG text, or an `<img>` with a data URI: see [`figure_html`]), so the page needs
/// no other file and no network.
pub fn to_html(blocks: &[Block], title: &str, svg: &dyn Fn(&str) -> Option<String>) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n<style>\nbody{{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}}\ntable{{border-collapse:collapse;margin:1em 0;font-size:0.9em}}\nth,td{{border:1px solid #bbb;padding:4px 8px;text-align:left}}\nth{{background:#eee}}\nfigure{{margin:1.5em 0}} figure svg,figure img{{max-width:100%;height:auto}}\nfigcaption{{font-style:italic;color:#444}}\n</style></head><body>\n",
        escape(title)
    );
    for b in blocks {
        match b {
            Block::Heading(l, t) => {
                let _ = writeln!(s, "<h{l}>{}</h{l}>", md_inline_to_html(t));
            }
            Block::Para(t) => {
                let _ = writeln!(s, "<p>{}</p>", md_inline_to_html(t));
            }
            Block::List(items) => {
                s.push_str("<ul>\n");
                for i in items {
                    let _ = writeln!(s, "<li>{}</li>", md_inline_to_html(i));
                }
                s.push_str("</ul>\n");
            }
            Block::Table(h, rows) => {
                s.push_str("<table><thead><tr>");
                for c in h {
                    let _ = write!(s, "<th>{}</th>", md_inline_to_html(c));
                }
                s.push_str("</tr></thead><tbody>\n");
                for r in rows {
                    s.push_str("<tr>");
                    for c in r {
                        let _ = write!(s, "<td>{}</td>", md_inline_to_html(c));
                    }
                    s.push_str("</tr>\n");
                }
                s.push_str("</tbody></table>\n");
            }
            Block::Figure(stem, caption) => {
                let body = svg(stem).unwrap_or_else(|| format!("<p>(figure {stem} missing)</p>"));
                let _ = writeln!(
                    s,
                    "<figure>{body}<figcaption>{}</figcaption></figure>",
                    md_inline_to_html(caption)
                );
            }
        }
    }
    s.push_str("</body></html>\n");
    s
}

/// SVG figures up to this size (256 KiB) are inlined in `report.html` as SVG, sharp at any
/// zoom; a larger one is inlined as its PNG if that is smaller in base64. A value-function
/// heatmap on the default 1000 × 1000 grid is about 3 MB of SVG against about 0.1 MB of PNG.
pub const INLINE_SVG_MAX_BYTES: u64 = 256 * 1024;

/// The HTML that inlines the figure `stem` of `dir` in `report.html`: its SVG text, or, if
/// that is over [`INLINE_SVG_MAX_BYTES`] (or missing) and the PNG in base64 is smaller, an
/// `<img>` with the PNG as a base64 data URI. `None` if the figure is missing.
pub fn figure_html(dir: &Path, stem: &str) -> Option<String> {
    let svg = dir.join(format!("{stem}.svg"));
    let svg_len = std::fs::metadata(&svg).map(|m| m.len()).ok();
    if svg_len.is_none_or(|n| n > INLINE_SVG_MAX_BYTES)
        && let Ok(png) = std::fs::read(dir.join(format!("{stem}.png")))
    {
        let encoded = base64(&png);
        if svg_len.is_none_or(|n| (encoded.len() as u64) < n) {
            return Some(format!(
                "<img alt=\"{}\" src=\"data:image/png;base64,{encoded}\">",
                escape(stem)
            ));
        }
    }
    std::fs::read_to_string(svg).ok()
}

/// Standard base64 (RFC 4648, with padding).
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if i <= chunk.len() {
                out.push(char::from(ALPHABET[((n >> shift) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}
