//! Post-processing of recorded channels: natural period and damping of a free decay,
//! and the amplitude of one harmonic.

/// Natural period and damping ratio of a free-decay record `y(t)` sampled every `dt`:
/// the mean spacing of successive upward mean-crossings (after the first) and the
/// logarithmic decrement of successive peaks. `None` if fewer than two cycles.
pub fn decay_period_and_damping(y: &[f32], dt: f64) -> Option<(f64, f64)> {
    let n = y.len();
    if n < 4 {
        return None;
    }
    let tail = &y[n * 3 / 4..];
    let mean = tail.iter().map(|v| f64::from(*v)).sum::<f64>() / tail.len() as f64;
    let d: Vec<f64> = y.iter().map(|v| f64::from(*v) - mean).collect();
    let mut ups = Vec::new();
    for k in 1..n {
        if d[k - 1] < 0.0 && d[k] >= 0.0 {
            // Linear interpolation of the crossing time.
            ups.push((k as f64 - d[k] / (d[k] - d[k - 1])) * dt);
        }
    }
    if ups.len() < 3 {
        return None;
    }
    let period = (ups[ups.len() - 1] - ups[1]) / (ups.len() - 2) as f64;
    // Peaks between successive up-crossings.
    let peaks: Vec<f64> = ups
        .windows(2)
        .map(|w| {
            let (a, b) = ((w[0] / dt) as usize, ((w[1] / dt) as usize).min(n - 1));
            d[a..=b].iter().copied().fold(f64::MIN, f64::max)
        })
        .collect();
    let decrement = if peaks.len() >= 2 && peaks[0] > 0.0 && peaks[1] > 0.0 {
        (peaks[0] / peaks[1]).ln()
    } else {
        0.0
    };
    let zeta = decrement
        / (4.0 * std::f64::consts::PI * std::f64::consts::PI + decrement * decrement).sqrt();
    Some((period, zeta))
}

/// Amplitude of the component at `omega` in `y` (least-squares fit of
/// `a cos ωt + b sin ωt + c` over samples `from..`), sampled every `dt`.
pub fn harmonic_amplitude(y: &[f32], dt: f64, omega: f64, from: usize) -> f64 {
    // Normal equations of the 3-parameter fit.
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut atb = nalgebra::Vector3::<f64>::zeros();
    for (k, v) in y.iter().enumerate().skip(from) {
        let t = k as f64 * dt;
        let row = nalgebra::Vector3::new((omega * t).cos(), (omega * t).sin(), 1.0);
        ata += row * row.transpose();
        atb += row * f64::from(*v);
    }
    match ata.lu().solve(&atb) {
        Some(p) => p[0].hypot(p[1]),
        None => 0.0,
    }
}
