//! Report outputs: the versioned JSON documents (`model`), SVG plots (`plot`), the
//! self-contained HTML report (`html`) and the terminal event table (`table`).

pub mod bandplot;
pub mod ground;
pub mod html;
pub mod model;
pub mod plot;
pub mod table;
