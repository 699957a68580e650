use prv_analysis::pipe::PipeCase;
use prv_analysis::pipe_cycles::{pipe_cycles, PipeCycleOptions};

#[test]
fn explore() {
    for (q, s, nt, steps, dsm) in [(3.0, Some(100.0), 50, 3, 0.5), (3.0, Some(100.0), 150, 3, 0.5), (10.0, None, 50, 150, 3.0), (3.0, None, 50, 150, 3.0)] {
        let case = PipeCase { q, zeta: 0.39, phi: 48.2, delta: 3.0 };
        let t = std::time::Instant::now();
        let r = pipe_cycles(&case, &PipeCycleOptions { stiffness: s, max_steps: steps, ntst: nt, ds_max: dsm, ..Default::default() });
        match r {
            Ok(r) => {
                println!("q={q} S={s:?} nt={nt} hopf {:?} time {:?}", r.hopf, t.elapsed());
                for (i, p) in r.points.iter().enumerate() { if i % 5 == 0 || i + 1 == r.points.len() { println!("  b={:.6} T={:.6} y1=[{:.5},{:.5}] st={} tme={:.2e} mu={:?}", p.beta, p.period, p.y1_min, p.y1_max, p.stable, p.trivial_multiplier_error, &p.multipliers[..3]); } }
                println!("folds {:?}\ngrazing {:?}\n{:?}", r.folds, r.grazing, r.diagnostics);
            }
            Err(e) => println!("q={q} S={s:?} error {e}"),
        }
    }
}
