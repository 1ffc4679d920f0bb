use climb::statics::{ForceProgram, ProgramSettings, Variant};
use climb::{Data, HoldSet, Model, Stance};
fn main() {
    let model = Model::from_urdf_file("robots/lemur.urdf").unwrap();
    let holds = HoldSet::from_file("holds/lemur_wall.yaml").unwrap();
    let stance = Stance::from_spec(
        &model,
        &holds,
        holds.stance("feasible").unwrap(),
        &Default::default(),
    )
    .unwrap();
    let mut data = Data::new(&model);
    climb::update_kinematics(&model, &mut data, &stance.base, &stance.q, &holds.gravity).unwrap();
    for (tol, refine, eq, ex, w) in [
        (1e-8, false, true, false, 0.01),
        (1e-8, false, true, true, 0.01),
        (1e-8, false, true, true, 0.001),
    ] {
        let mut s = ProgramSettings::default();
        s.solve.tolerance = tol;
        s.solve.iterative_refinement = refine;
        s.solve.equilibrate = eq;
        s.explicit_torques = ex;
        let mut p = ForceProgram::new(
            &model,
            &holds,
            &stance.contacts,
            Variant::Torque { centering: w },
            &s,
        )
        .unwrap();
        p.update(&data, &[0.0; 6]).unwrap();
        let n: usize = std::env::var("N")
            .map(|v| v.parse().unwrap())
            .unwrap_or(2000);
        let t = std::time::Instant::now();
        for _ in 0..n {
            p.update(&data, &[0.0; 6]).unwrap();
            p.solve();
        }
        let dt = t.elapsed().as_secs_f64() / n as f64 * 1e6;
        let t2 = std::time::Instant::now();
        for _ in 0..n {
            p.update(&data, &[0.0; 6]).unwrap();
        }
        let du = t2.elapsed().as_secs_f64() / n as f64 * 1e6;
        println!("   update alone {du:.1} µs");
        println!("explicit {ex} tol {tol:e} refine {refine} equil {eq}: {dt:.1} µs, {} iterations, obj {:.9}, vars {} rows {}", p.solver().unwrap().iterations(), p.objective(), p.num_variables(), p.num_rows());
    }
}
