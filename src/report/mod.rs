//! Renderers of the documents in `doc`: SVG plots (`plot`, `bandplot`), the self-contained HTML
//! reports (`html` for a replay, `ground` for a ground prediction) and the terminal tables
//! (`table`). No document type lives here; renderers take a document and return text.

pub mod bandplot;
pub mod ground;
pub mod html;
pub mod plot;
pub mod summary;
pub mod table;
