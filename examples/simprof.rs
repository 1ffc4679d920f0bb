use climb::sim::{cfc_controller, simulate, NoObserver, Scenario, Simulation};
use std::time::Instant;
fn main() {
    let sc = Scenario::from_file("scenarios/lemur_maneuver.yaml").unwrap();
    let reps: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(5);
    let mode = std::env::args().nth(2).unwrap_or_default();
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let mut c = cfc_controller(&sc).unwrap();
        let t0 = Instant::now();
        if mode == "norec" {
            let mut sim = Simulation::new(&sc).unwrap();
            sim.run(&mut c, &mut NoObserver, f64::INFINITY);
        } else {
            let r = simulate(&sc, &mut c, &mut NoObserver).unwrap();
            assert!(r.completed);
        }
        let dt = t0.elapsed().as_secs_f64();
        best = best.min(dt / 7000.0 * 1e6);
    }
    println!("best {best:.3} us/step");
}
