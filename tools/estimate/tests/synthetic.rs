//! Synthetic ground truth: parameters unlike the paper's, generated here.

use legsim_estimate::{
    GaitData, Impedance, Options, Sections, estimate, evaluate, impedance_minima,
};

fn truth() -> Impedance {
    Impedance {
        k: vec![150.0, 400.0, -900.0, 1200.0, -600.0],
        d: vec![2.0, 5.0, -8.0, 12.0, -6.0],
        theta_eq: vec![-0.12, 0.08, 0.21],
        sections: Sections::from_boundaries(&[0.25, 0.55]).unwrap(),
        stance_end: 0.6,
    }
}

/// A smooth periodic joint trajectory with its exact velocity (stride 1.1 s).
fn stride(imp: &Impedance, n: usize) -> GaitData {
    let w = std::f64::consts::TAU;
    let period = 1.1;
    let mut d = GaitData::default();
    for i in 0..=n {
        let t = i as f64 / n as f64;
        let theta =
            0.2 * (w * t).sin() + 0.1 * (2.0 * w * t + 0.3).cos() + 0.05 * (3.0 * w * t).sin();
        let dtheta = w
            * (0.2 * (w * t).cos() - 0.2 * (2.0 * w * t + 0.3).sin() + 0.15 * (3.0 * w * t).cos());
        d.t.push(t);
        d.theta.push(theta);
        d.theta_dot.push(dtheta / period);
        d.tau.push(imp.torque(t, theta, dtheta / period));
    }
    d.format = "synthetic".into();
    d
}

fn options(imp: &Impedance) -> Options {
    Options {
        boundaries: imp.sections.ends()[..imp.sections.count() - 1].to_vec(),
        stance_end: imp.stance_end,
        ..Options::default()
    }
}

fn relative_error(est: &[f64], truth: &[f64]) -> f64 {
    est.iter()
        .zip(truth)
        .map(|(e, t)| (e - t).abs() / t.abs())
        .fold(0.0, f64::max)
}

#[test]
fn truth_is_strictly_positive() {
    let (k, d) = impedance_minima(&truth(), 1e-3);
    assert!(k > 1.0 && d > 0.5, "{k} {d}");
}

#[test]
fn noise_free_data_recovers_the_parameters() {
    let imp = truth();
    let data = stride(&imp, 400);
    let e = estimate(&data, &options(&imp)).unwrap();
    let (ek, ed, et) = (
        relative_error(&e.impedance.k, &imp.k),
        relative_error(&e.impedance.d, &imp.d),
        relative_error(&e.impedance.theta_eq, &imp.theta_eq),
    );
    println!(
        "relative errors k {ek:e} d {ed:e} theta_eq {et:e}, {} QPs",
        e.qp_solves
    );
    assert!(
        ek < 1e-6 && ed < 1e-6 && et < 1e-6,
        "k {ek:e} d {ed:e} theta_eq {et:e}"
    );
    assert!(e.fit.rmse < 1e-6 * evaluate(&imp, &data).rmse.max(1.0));
}

/// Deterministic standard normal samples (xorshift + Box-Muller).
fn normal_noise(n: usize, mut state: u64) -> Vec<f64> {
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let (u1, u2) = (uniform().max(1e-300), uniform());
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        })
        .collect()
}

#[test]
fn noisy_data_fits_to_the_noise_level() {
    let imp = truth();
    let mut data = stride(&imp, 400);
    let rms = (data.tau.iter().map(|v| v * v).sum::<f64>() / data.len() as f64).sqrt();
    let sigma = 0.02 * rms;
    let noise = normal_noise(data.len(), 0x2545_f491_4f6c_dd1d);
    for (tau, z) in data.tau.iter_mut().zip(noise) {
        *tau += sigma * z;
    }
    let e = estimate(&data, &options(&imp)).unwrap();
    println!(
        "rmse {} vs noise {sigma}, theta_eq {:?}",
        e.fit.rmse, e.impedance.theta_eq
    );
    assert!(
        e.fit.rmse <= 1.05 * sigma && e.fit.rmse >= 0.85 * sigma,
        "{} vs {sigma}",
        e.fit.rmse
    );
    assert!(e.k_min >= -1e-9 && e.d_min >= -1e-9);
}

/// The stance means' standard errors speak about identifiability: with a little torque noise
/// the known stride's K and D are both identified (errors well below the means), and when the
/// joint has no damping (the torque's velocity part is the noise's) D is said to be
/// unidentified while K still is.
#[test]
fn standard_errors_say_when_the_data_cannot_identify_d() {
    let imp = truth();
    let mut data = stride(&imp, 400);
    // Deterministic "noise" of 0.5 N.m (a hash of the index), so that the residual is not zero.
    let noise = |i: usize| ((i as f64 * 12.9898).sin() * 43_758.545_3).fract() - 0.5;
    for (i, tau) in data.tau.iter_mut().enumerate() {
        *tau += noise(i);
    }
    let est = estimate(&data, &options(&imp)).unwrap();
    let m = est.stance_means.expect("enough samples");
    assert!(m.stiffness_se < 0.1 * m.stiffness.abs(), "{m:?}");
    assert!(m.damping_se < 0.5 * m.damping.abs(), "{m:?}");
    assert!(m.unidentified().is_empty(), "{:?}", m.unidentified());

    // A joint without damping: whatever D the fit finds is the noise's, K is still identified.
    let mut faint = imp.clone();
    faint.d.iter_mut().for_each(|d| *d = 0.0);
    let mut data = stride(&faint, 400);
    for (i, tau) in data.tau.iter_mut().enumerate() {
        *tau += noise(i);
    }
    let est = estimate(&data, &options(&faint)).unwrap();
    let m = est.stance_means.unwrap();
    let said = m.unidentified();
    assert!(
        said.iter().any(|s| s.contains("do not identify D")),
        "{m:?} {said:?}"
    );
    assert!(!said.iter().any(|s| s.contains("identify K")), "{said:?}");
}
