//! Application wiring for the CLI subcommands (anyhow allowed here).
