//! The `metrovib` command-line entry point.
fn main() {}
