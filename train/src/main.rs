//! `train`: the CNN without the coordinator (see `train::cli`).

fn main() -> anyhow::Result<()> {
    train::cli::main()
}
