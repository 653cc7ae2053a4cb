//! `worker`: leases cases from a coordinator, simulates and uploads them (see
//! `moorfarm::cli` and the `worker` crate).

fn main() -> anyhow::Result<()> {
    moorfarm::cli::worker_main()
}
