use prv_analysis::*;
use prv_model::VesselValvePipe;
use std::time::Instant;
fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let p = VesselValvePipe::parameters(0.39, 3.0, a[0], a[1], a[2], 48.2).unwrap();
    let h = pipe_emergency_history(3.0);
    let t = Instant::now();
    let s = steady_state_pipe(
        &VesselValvePipe::default(),
        &p,
        &h,
        &SteadyOptions::default(),
    );
    println!("{:?}", t.elapsed());
    match s {
        Ok(s) => println!(
            "{} settled {} y1 {:.4} {:.4} imp {} steps {} {:?}",
            s.class.name(),
            s.settled,
            s.y1_min,
            s.y1_max,
            s.impacts,
            s.stats.steps,
            s.trend
        ),
        Err(e) => println!("ERR {e}"),
    }
}
