//! `worker`: leases cases from a coordinator, simulates and uploads them (see the
//! `worker` crate).

fn main() -> anyhow::Result<()> {
    worker::cli::main()
}
