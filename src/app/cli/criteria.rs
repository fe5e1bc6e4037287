//! `metrovib criteria`: the criteria catalogue with the ids used in `site.toml`.

use super::output::stdout_write;
use crate::report::summary::criteria_list;
use anyhow::Result;

pub fn run() -> Result<()> {
    stdout_write(&criteria_list(&crate::criteria::catalog()))
}
