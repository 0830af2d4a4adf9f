mod common;
use common::*;
use covalid_numerics::identification::*;

fn report(name: &str, s: &Structure, id: &Identification) {
    println!("== {name}: {} modes, dt {:e}", id.modes.len(), id.dt_s);
    for e in s.poles() {
        let (fe, ze) = freq_damping(e);
        let best = id.modes.iter().min_by(|a, b| (a.freq_hz - fe).abs().total_cmp(&(b.freq_hz - fe).abs()));
        if let Some(b) = best {
            println!("  exact {fe:.4} {ze:.5}  got {:.4} {:.5}  df {:+.1e} dz {:+.1e} std_hz {:.1e} std_z {:.1e} fit {:.1e} {:.1e} share {:.2} mult {:?} mpc {:.4}",
                b.freq_hz, b.damping_ratio, b.freq_hz / fe - 1.0, b.damping_ratio / ze - 1.0, b.std_hz, b.std_damping, b.fit_std_hz.unwrap_or(f64::NAN), b.fit_std_damping.unwrap_or(f64::NAN), b.selection.order_share, b.multiplicity, b.shape.mpc);
        }
    }
    for m in &id.modes { print!(" {:.3}", m.freq_hz); }
    println!();
    println!("  frac min {:.6} refinement {:?}", id.frac.iter().copied().fold(1.0, f64::min), id.model.refinement.as_ref().map(|r| (r.accepted, r.iterations, r.cost)));
}

#[test]
fn explore() {
    let s = chain(&[1.0, 1.0, 1.0, 1.0, 1.0], &[3e6, 2e6, 2e6, 1.5e6, 1e6]).rayleigh(2.0, 2e-5);
    let f = lines(0.25, 0.25, 2100);
    let frf = s.frf(&f, &[0, 1, 2, 3, 4], &[0]);
    for it in [30, 100, 300] {
    println!("######## SK iterations {it}");
    let mut params = IdentificationParams::default();
    params.lsfd.max_refine_iterations = it;
    report("noise-free 1 ref", &s, &identify(&frf, &params).unwrap());
    report("1% noise 1 ref", &s, &identify(&with_noise(&frf, 0.01, 1), &params).unwrap());
    let frf2 = s.frf(&f, &[0, 1, 2, 3, 4], &[0, 4]);
    report("noise-free 2 ref", &s, &identify(&frf2, &params).unwrap());
    report("1% noise 2 ref", &s, &identify(&with_noise(&frf2, 0.01, 1), &params).unwrap());
    }
}

#[test]
fn timing() {
    let s = chain(&[1.0, 1.2, 0.9, 1.1, 1.0], &[3e6, 2e6, 2e6, 1.5e6, 1e6]).rayleigh(2.0, 2e-5);
    let f = lines(0.25, 0.25, 2000);
    for (outs, ins) in [(vec![0, 2, 4], vec![0, 2, 4]), (vec![0, 1, 2, 3, 4, 0, 1, 2, 3], vec![4])] {
        let frf = with_noise(&s.frf(&f, &outs, &ins), 0.001, 3);
        for it in [0, 1, 2] {
            let t = std::time::Instant::now();
            let est = plscf(&frf, Band::all(), &PlscfParams { min_order: 1, max_order: 60, edge_margin: 0.1, reweighting_iterations: it }).unwrap();
            println!("{}x{} sk {it}: {:?} orders {}", outs.len(), ins.len(), t.elapsed(), est.orders.len());
        }
    }
}
