//! Reports: serialisable results and their exporters (CSV, JSON, Markdown, HTML, figures).

pub mod plot;
