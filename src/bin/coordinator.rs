//! `coordinator`: the farm's coordinator (see the `coordinator` crate).

fn main() -> anyhow::Result<()> {
    coordinator::cli::main()
}
