//! Force-law tests: forces are minus the energy gradient (central differences), free
//! structures carry no net force or torque, and results do not depend on the thread count.
use bolus::fiber::{
    ActivationProfile, ActivationWave, ActiveStrain, Beam, ForceCore, MuscleActivation, Spring,
    SpringLaw, Structure, Target,
};

/// Small deterministic generator (xorshift64*), so the tests need no extra dependency.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64) / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
    fn index(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// A random structure on `n` nodes in the unit cube: `ns` springs whose rest length is the
/// current length times a factor in `stretch` (so the sign of `l - L` is controlled), `nb`
/// beams on random node triples.
fn random_structure(
    rng: &mut Rng,
    n: usize,
    ns: usize,
    nb: usize,
    stretch: (f64, f64),
    law: impl Fn(usize) -> (SpringLaw, bool),
) -> Structure {
    let nodes: Vec<[f64; 3]> = (0..n)
        .map(|_| [rng.next(), rng.next(), rng.next()])
        .collect();
    let mut springs = Vec::new();
    while springs.len() < ns {
        let (i, j) = (rng.index(n), rng.index(n));
        let l = dist(nodes[i], nodes[j]);
        if i == j || l < 0.1 {
            continue;
        }
        let (lw, tension_only) = law(springs.len());
        let rest = l / rng.range(stretch.0, stretch.1);
        springs.push(
            Spring::new(i, j, rng.range(0.5, 2.0), rest)
                .with_law(lw)
                .with_tension_only(tension_only),
        );
    }
    let mut beams = Vec::new();
    while beams.len() < nb {
        let (i, j, k) = (rng.index(n), rng.index(n), rng.index(n));
        if i == j || j == k || i == k {
            continue;
        }
        beams.push(Beam::new(i, j, k, rng.range(0.5, 2.0)));
    }
    Structure {
        nodes,
        springs,
        beams,
        targets: vec![],
        ..Default::default()
    }
}

fn energy_at(core: &mut ForceCore, s: &Structure, x: &[[f64; 3]]) -> f64 {
    core.compute(s, x, None, 0.0).unwrap()
}

/// Max over nodes and components of |F - (-dE/dX)_fd|, relative to max |F|.
fn gradient_error(s: &Structure) -> f64 {
    let mut core = ForceCore::new(s).unwrap();
    let mut x = s.nodes.clone();
    energy_at(&mut core, s, &x);
    let f = core.forces().to_vec();
    let h = 1e-6;
    let mut err: f64 = 0.0;
    let mut fmax: f64 = 0.0;
    for n in 0..x.len() {
        for a in 0..3 {
            let x0 = x[n][a];
            x[n][a] = x0 + h;
            let ep = energy_at(&mut core, s, &x);
            x[n][a] = x0 - h;
            let em = energy_at(&mut core, s, &x);
            x[n][a] = x0;
            let fd = -(ep - em) / (2.0 * h);
            err = err.max((f[n][a] - fd).abs());
            fmax = fmax.max(f[n][a].abs());
        }
    }
    assert!(fmax > 0.0, "test structure carries no force");
    err / fmax
}

#[test]
fn linear_springs_are_energy_gradients() {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    // Both signs of l - L.
    let s = random_structure(&mut rng, 12, 30, 0, (0.7, 1.4), |_| {
        (SpringLaw::Linear, false)
    });
    let e = gradient_error(&s);
    eprintln!("gradient relative error {e:e}");
    assert!(e < 1e-8, "linear: relative error {e:e}");
}

#[test]
fn appendix_springs_are_energy_gradients() {
    let mut rng = Rng(0x0bad_cafe_dead_beef);
    let s = random_structure(&mut rng, 12, 30, 0, (0.7, 1.4), |_| {
        (SpringLaw::Appendix, false)
    });
    let e = gradient_error(&s);
    eprintln!("gradient relative error {e:e}");
    assert!(e < 1e-8, "appendix: relative error {e:e}");
}

#[test]
fn tension_only_springs_in_tension_are_energy_gradients() {
    let mut rng = Rng(0x5eed_5eed_5eed_5eed);
    // All stretched (l/L in 1.05..1.4), mixed laws, all tension-only.
    let s = random_structure(&mut rng, 12, 30, 0, (1.05, 1.4), |e| {
        let law = if e % 2 == 0 {
            SpringLaw::Linear
        } else {
            SpringLaw::Appendix
        };
        (law, true)
    });
    let e = gradient_error(&s);
    eprintln!("gradient relative error {e:e}");
    assert!(e < 1e-8, "tension-only: relative error {e:e}");
}

#[test]
fn tension_only_springs_carry_nothing_in_compression() {
    let mut rng = Rng(77);
    let s = random_structure(&mut rng, 8, 10, 0, (0.5, 0.95), |_| {
        (SpringLaw::Linear, true)
    });
    let mut core = ForceCore::new(&s).unwrap();
    let e = core.compute(&s, &s.nodes, None, 0.0).unwrap();
    assert_eq!(e, 0.0);
    assert!(core.forces().iter().all(|f| *f == [0.0; 3]));
}

#[test]
fn beams_are_energy_gradients() {
    let mut rng = Rng(0xfeed_f00d_1234_4321);
    let s = random_structure(&mut rng, 10, 0, 20, (1.0, 1.0), |_| {
        (SpringLaw::Linear, false)
    });
    let e = gradient_error(&s);
    eprintln!("gradient relative error {e:e}");
    assert!(e < 1e-8, "beams: relative error {e:e}");
}

#[test]
fn beam_force_matches_paper_stencil() {
    // [F1 F2 F3] = -c [1 -2 1]^T (X1 - 2 X2 + X3): a bent three-node beam.
    let s = Structure {
        nodes: vec![[0.0, 0.0, 0.0], [1.0, 0.5, 0.0], [2.0, 0.0, 0.0]],
        springs: vec![],
        beams: vec![Beam::new(0, 1, 2, 3.0)],
        targets: vec![],
        ..Default::default()
    };
    let mut core = ForceCore::new(&s).unwrap();
    let e = core.compute(&s, &s.nodes, None, 0.0).unwrap();
    // X1 - 2 X2 + X3 = (0, -1, 0).
    assert_eq!(
        core.forces(),
        &[[0.0, 3.0, 0.0], [0.0, -6.0, 0.0], [0.0, 3.0, 0.0]]
    );
    assert_eq!(e, 1.5);
}

#[test]
fn spring_laws_match_closed_forms() {
    // One spring along x, K = 2, L = 1, l = 1.25.
    let x = vec![[0.0, 0.0, 0.0], [1.25, 0.0, 0.0]];
    for (law, f, e) in [
        (SpringLaw::Linear, 2.0 * 0.25, 0.5 * 2.0 * 0.0625),
        (
            SpringLaw::Appendix,
            2.0 * 0.25 / 1.5625,
            2.0 * (1.25f64.ln() + 0.8 - 1.0),
        ),
    ] {
        let s = Structure {
            nodes: x.clone(),
            springs: vec![Spring::new(0, 1, 2.0, 1.0).with_law(law)],
            ..Default::default()
        };
        let mut core = ForceCore::new(&s).unwrap();
        let en = core.compute(&s, &x, None, 0.0).unwrap();
        assert!((core.forces()[0][0] - f).abs() < 1e-15, "{law:?}");
        assert_eq!(core.forces()[1][0], -core.forces()[0][0]);
        assert!((en - e).abs() < 1e-15, "{law:?}: {en} vs {e}");
    }
}

fn free_structure(rng: &mut Rng) -> Structure {
    random_structure(rng, 40, 120, 40, (0.7, 1.4), |e| match e % 4 {
        0 => (SpringLaw::Linear, false),
        1 => (SpringLaw::Appendix, false),
        2 => (SpringLaw::Linear, true),
        _ => (SpringLaw::Appendix, true),
    })
}

#[test]
fn free_structure_has_no_net_force_or_torque() {
    let mut rng = Rng(0xabcdef);
    let mut s = free_structure(&mut rng);
    // Move the nodes off the reference configuration and away from the origin, so torques
    // are not trivially small.
    for x in &mut s.nodes {
        for c in x.iter_mut() {
            *c = 3.0 + *c + 0.1 * rng.range(-1.0, 1.0);
        }
    }
    let mut core = ForceCore::new(&s).unwrap();
    core.compute(&s, &s.nodes, None, 0.0).unwrap();
    let mut total = [0.0; 3];
    let mut torque = [0.0; 3];
    let (mut fsum, mut tsum) = (0.0, 0.0);
    for (x, f) in s.nodes.iter().zip(core.forces()) {
        let tq = [
            x[1] * f[2] - x[2] * f[1],
            x[2] * f[0] - x[0] * f[2],
            x[0] * f[1] - x[1] * f[0],
        ];
        for a in 0..3 {
            total[a] += f[a];
            torque[a] += tq[a];
        }
        fsum += (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        tsum += (tq[0] * tq[0] + tq[1] * tq[1] + tq[2] * tq[2]).sqrt();
    }
    let fr = total.iter().map(|v| v.abs()).fold(0.0, f64::max) / fsum;
    let tr = torque.iter().map(|v| v.abs()).fold(0.0, f64::max) / tsum;
    eprintln!("net force rel {fr:e}, net torque rel {tr:e}");
    assert!(fsum > 1.0 && tsum > 1.0);
    assert!(fr < 1e-12, "net force / sum|F| = {fr:e}");
    assert!(tr < 1e-12, "net torque / sum|X x F| = {tr:e}");
}

#[test]
fn forces_identical_for_one_and_two_threads() {
    // Larger than one chunk (1024) for every element kind, so the chunks really run in
    // parallel.
    let mut rng = Rng(42);
    let mut s = random_structure(&mut rng, 3000, 5000, 2500, (0.7, 1.4), |e| {
        if e % 2 == 0 {
            (SpringLaw::Linear, e % 3 == 0)
        } else {
            (SpringLaw::Appendix, false)
        }
    });
    for (e, sp) in s.springs.iter_mut().enumerate() {
        sp.rest_fn = (e % 5 == 0).then_some(0);
        sp.z_ref = 200.0 * (e as f64) / 5000.0;
    }
    s.targets = (0..1500)
        .map(|n| Target {
            node: 2 * n,
            x0: [0.5, 0.5, 0.5],
            kappa: 1.0 + n as f64 * 1e-3,
            eta: 0.1,
        })
        .collect();
    let u: Vec<[f64; 3]> = (0..3000)
        .map(|_| [rng.next(), rng.next(), rng.next()])
        .collect();
    let act = MuscleActivation {
        strain: ActiveStrain::Active,
        wave: ActivationWave {
            length: 200.0,
            speed: 100.0,
            segment: 60.0,
            t0: 0.0,
        },
        profile: ActivationProfile::Gaussian {
            a0: 0.4,
            lambda: 10.0,
        },
    };
    s.rest_laws.register(act);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut core = ForceCore::new(&s).unwrap();
            let e = core.compute(&s, &s.nodes, Some(&u), 1.0).unwrap();
            // A second call reuses the buffers and must give the same again.
            let e2 = core.compute(&s, &s.nodes, Some(&u), 1.0).unwrap();
            assert_eq!(e.to_bits(), e2.to_bits());
            (core.forces().to_vec(), e, core.rest_lengths().to_vec())
        })
    };
    let (f1, e1, r1) = run(1);
    let (f2, e2, r2) = run(2);
    assert_eq!(e1.to_bits(), e2.to_bits());
    assert!(f1
        .iter()
        .zip(&f2)
        .all(|(a, b)| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())));
    assert_eq!(r1, r2);
    // The activation did shorten some springs (those with 100 < z < 160 at t = 1).
    assert!(r1.iter().zip(&s.springs).any(|(r, sp)| *r < sp.rest_length));
}

#[test]
fn target_force_and_damping() {
    let s = Structure {
        nodes: vec![[1.0, 2.0, 3.0]],
        targets: vec![Target {
            node: 0,
            x0: [0.0, 2.0, 4.0],
            kappa: 2.0,
            eta: 0.5,
        }],
        ..Default::default()
    };
    let mut core = ForceCore::new(&s).unwrap();
    let e = core
        .compute(&s, &s.nodes, Some(&[[1.0, 0.0, -2.0]]), 0.0)
        .unwrap();
    assert_eq!(core.forces()[0], [-2.5, 0.0, 3.0]);
    assert_eq!(e, 2.0);
}

#[test]
fn core_rejects_mismatched_inputs() {
    let mut s = Structure {
        nodes: vec![[0.0; 3], [1.0, 0.0, 0.0]],
        springs: vec![Spring::new(0, 1, 1.0, 1.0)],
        ..Default::default()
    };
    s.springs[0].rest_fn = Some(0);
    // a spring whose law is not registered is refused when the core is built ...
    assert!(ForceCore::new(&s).is_err());
    s.rest_laws.register(|r0: f64, _z: f64, _t: f64| 0.5 * r0);
    let mut core = ForceCore::new(&s).unwrap();
    // ... and when the structure passed to `compute` has lost it
    let lost = Structure {
        rest_laws: Default::default(),
        ..s.clone()
    };
    assert!(core.compute(&lost, &s.nodes, None, 0.0).is_err());
    assert!(core.compute(&s, &s.nodes[..1], None, 0.0).is_err());
    let bad = Structure {
        springs: vec![Spring::new(0, 5, 1.0, 1.0)],
        ..s.clone()
    };
    assert!(ForceCore::new(&bad).is_err());
}
