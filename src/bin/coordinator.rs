//! `coordinator`: the farm's coordinator (see `moorfarm::cli`).

fn main() -> anyhow::Result<()> {
    moorfarm::cli::coordinator_main()
}
