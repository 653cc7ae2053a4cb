//! Packing and unpacking one full-size trace (9 × 18,001 f32 of an irregular sea
//! response): `cargo bench -p moorfarm-proto --bench packed`.

use proto::Trace;

fn main() {
    divan::main();
}

fn full_trace() -> Vec<u8> {
    let mut t = Trace::with_capacity(0.05, 18_001);
    for k in 0..18_001 {
        let s = k as f64 * 0.05;
        t.push(std::array::from_fn(|c| {
            let scale = if c < 6 { 1.0 } else { 1.0e6 };
            let sea: f64 = (0..30)
                .map(|j| ((0.3 + 0.04 * j as f64) * s + (j * (c + 3)) as f64).sin())
                .sum();
            scale * (1.0 + 0.1 * sea)
        }));
    }
    t.to_bytes()
}

#[divan::bench(sample_count = 50)]
fn pack(b: divan::Bencher) {
    let binary = full_trace();
    b.bench(|| proto::packed::pack(divan::black_box(&binary)));
}

#[divan::bench(sample_count = 50)]
fn unpack(b: divan::Bencher) {
    let packed = proto::packed::pack(&full_trace()).unwrap_or_default();
    b.bench(|| proto::packed::unpack(divan::black_box(&packed), usize::MAX));
}

#[divan::bench(sample_count = 50)]
fn check_bytes(b: divan::Bencher) {
    let binary = full_trace();
    b.bench(|| Trace::check_bytes(divan::black_box(&binary)).is_ok());
}

/// What the coordinator does with a packed upload: validated without unpacking it whole.
#[divan::bench(sample_count = 50)]
fn check_packed(b: divan::Bencher) {
    let packed = proto::packed::pack(&full_trace()).unwrap_or_default();
    b.bench(|| proto::packed::check(divan::black_box(&packed), usize::MAX).is_ok());
}
