//! The run loop: any [`Controller`] at its own rate over the faster physics step, sensor
//! noise and pushes applied, every tick and event handed to an [`Observer`]. A
//! [`Simulation`] is set up once; its loop allocates nothing (the observer may: the
//! [`Recorder`](super::Recorder) keeps the time series).

use super::physics::{ContactMode, Event, Physics};
use super::scenario::Scenario;
use crate::control::{Command, Controller, State};
use crate::error::Result;
use crate::math::Vec3;

/// What an observer sees at a controller tick, after the controller stepped.
#[derive(Debug)]
pub struct TickView<'a, 'm> {
    /// The physical state (true base pose, angles, velocities, contacts and their forces).
    pub physics: &'a Physics<'m>,
    /// What the controller measured (noise included).
    pub state: &'a State,
    /// What it commanded.
    pub command: &'a Command,
    /// Fraction of the scenario's duration done.
    pub fraction: f64,
}

/// Watches a run: called at every controller tick and for every physics event. Both
/// default to doing nothing.
pub trait Observer {
    /// A controller tick.
    fn tick(&mut self, _tick: &TickView<'_, '_>) {}
    /// A physics event (slip, release) at `time` (s).
    fn event(&mut self, _time: f64, _event: &Event) {}
}

/// An observer that does nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoObserver;
impl Observer for NoObserver {}

/// Two observers in turn.
impl<A: Observer + ?Sized, B: Observer + ?Sized> Observer for (&mut A, &mut B) {
    fn tick(&mut self, t: &TickView<'_, '_>) {
        self.0.tick(t);
        self.1.tick(t);
    }
    fn event(&mut self, time: f64, e: &Event) {
        self.0.event(time, e);
        self.1.event(time, e);
    }
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub struct RunEnd {
    /// The robot fell (lost every hold, or left the plan by more than 0.2 m).
    pub fell: bool,
    /// Why the run stopped early, if it did (divergence).
    pub stopped: Option<String>,
    /// Simulated time (s).
    pub time: f64,
}

/// Small deterministic Gaussian noise (xorshift + Box–Muller).
struct Noise(u64);
impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn gauss(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// A scenario set up to run: the physics on the true holds, the measured state, the
/// command, the noise. [`run`](Self::run) allocates nothing.
pub struct Simulation<'s> {
    scenario: &'s Scenario,
    /// The physical world.
    pub physics: Physics<'s>,
    state: State,
    cmd: Command,
    noise: Noise,
    step: usize,
    steps: usize,
    per_tick: usize,
    dt: f64,
    /// How the run ended early (a fall, a divergence), once it has.
    ended: Option<RunEnd>,
}

impl std::fmt::Debug for Simulation<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("step", &self.step)
            .field("steps", &self.steps)
            .finish()
    }
}

impl<'s> Simulation<'s> {
    /// Sets up `sc`: the robot at rest in its true stance on the true holds.
    ///
    /// # Errors
    /// As [`Physics::new`]; [`Error::InvalidInput`](crate::Error::InvalidInput) for rates that
    /// are not positive or a run longer than [`MAX_STEPS`](super::MAX_STEPS) physics steps.
    pub fn new(sc: &'s Scenario) -> Result<Simulation<'s>> {
        // A scenario made or edited in code is bounded as a loaded one is.
        let steps = sc.duration * sc.physics_rate;
        let rates_ok = sc.physics_rate > 0.0 && sc.controller_rate > 0.0;
        if !(rates_ok && steps.is_finite() && (0.0..=super::MAX_STEPS).contains(&steps)) {
            return Err(crate::error::Error::invalid(
                "simulation length",
                format!(
                    "{} s at {} Hz (physics) and {} Hz (controller): rates must be > 0 and the run at most {} steps",
                    sc.duration, sc.physics_rate, sc.controller_rate, super::MAX_STEPS
                ),
            ));
        }
        let m = &sc.model;
        let tmax = m.torque_limits(sc.torque_limit);
        let contacts = Physics::contacts_of(&sc.true_stance, &sc.true_holds);
        let mut physics = Physics::new(
            m,
            sc.true_stance.base,
            sc.true_stance.q.clone(),
            sc.true_holds.gravity,
            contacts,
            tmax,
        )?;
        // A climb: every hold a limb of the plan goes to can be touched by it.
        for &(e, h) in &sc.sim_contacts()[physics.contacts.len()..] {
            physics.add_touchable(e, sc.true_holds.get(h).clone(), h)?;
        }
        // The hold set's obstacles stop the end effectors.
        physics.joint_limits = sc.joint_limits;
        if sc.solid_obstacles {
            physics.add_obstacles(sc.environment.clone());
            if let Some(links) = &sc.link_contacts {
                physics.add_link_contacts((**links).clone());
            }
        }
        let state = State {
            time: 0.0,
            base: physics.base,
            q: physics.q.clone(),
            v: physics.v.clone(),
            forces: if sc.force_sensors {
                vec![Vec3::zeros(); m.end_effectors().len()]
            } else {
                Vec::new()
            },
        };
        Ok(Simulation {
            scenario: sc,
            physics,
            state,
            cmd: Command::new(m.nq()),
            noise: Noise(sc.disturbances.noise_seed.wrapping_mul(0x9E3779B97F4A7C15) | 1),
            step: 0,
            steps: (sc.duration * sc.physics_rate).round() as usize,
            per_tick: (sc.physics_rate / sc.controller_rate).round().max(1.0) as usize,
            dt: 1.0 / sc.physics_rate,
            ended: None,
        })
    }

    /// Runs physics steps with `controller` ticking at its rate until the scenario's end or
    /// `until` seconds of simulated time, whichever comes first (call again to go on), or
    /// until the robot falls or the physics diverges (after which it does nothing more and
    /// returns the same end). No allocation (beyond the observer's).
    pub fn run(
        &mut self,
        controller: &mut dyn Controller,
        observer: &mut dyn Observer,
        until: f64,
    ) -> RunEnd {
        if let Some(end) = &self.ended {
            return end.clone();
        }
        let end = self.advance(controller, observer, until);
        if end.fell || end.stopped.is_some() {
            self.ended = Some(end.clone());
        }
        end
    }

    fn advance(
        &mut self,
        controller: &mut dyn Controller,
        observer: &mut dyn Observer,
        until: f64,
    ) -> RunEnd {
        let sc = self.scenario;
        let nq = sc.model.nq();
        let (qn, bn) = sc.disturbances.sensor_noise;
        let phys = &mut self.physics;
        while self.step < self.steps && phys.time < until - 0.5 * self.dt {
            if self.step % self.per_tick == 0 {
                let state = &mut self.state;
                state.time = phys.time;
                state.base = phys.base;
                for i in 0..nq {
                    state.q[i] = phys.q[i]
                        + if qn > 0.0 {
                            qn * self.noise.gauss()
                        } else {
                            0.0
                        };
                }
                if bn > 0.0 {
                    let n = &mut self.noise;
                    state.base.translation.vector +=
                        Vec3::new(n.gauss(), n.gauss(), n.gauss()) * bn;
                }
                state.v.copy_from_slice(&phys.v);
                phys.end_effector_forces(&mut state.forces);
                controller.step(state, &mut self.cmd);
                observer.tick(&TickView {
                    physics: phys,
                    state,
                    command: &self.cmd,
                    fraction: self.step as f64 / self.steps as f64,
                });
                let err =
                    (self.cmd.desired.translation.vector - phys.base.translation.vector).norm();
                if err > 0.2
                    || phys
                        .hold_contacts()
                        .iter()
                        .all(|c| c.mode == ContactMode::Free)
                {
                    return RunEnd {
                        fell: true,
                        stopped: None,
                        time: phys.time,
                    };
                }
                if controller.finished() {
                    // Nothing more to happen: the run ends here (and stays ended).
                    self.steps = self.step;
                    break;
                }
            }
            phys.base_wrench = [0.0; 6];
            if let Some(p) = &sc.disturbances.push {
                if phys.time >= p.time && phys.time < p.time + p.duration {
                    phys.base_wrench = [p.force.x, p.force.y, p.force.z, 0.0, 0.0, 0.0];
                }
            }
            self.step += 1;
            match phys.step(&self.cmd.tau, self.dt) {
                Ok(_) => {
                    for e in phys.events() {
                        observer.event(phys.time, e);
                    }
                }
                Err(e) => {
                    let fell = phys
                        .hold_contacts()
                        .iter()
                        .all(|c| c.mode == ContactMode::Free);
                    return RunEnd {
                        fell,
                        stopped: Some(e.to_string()),
                        time: phys.time,
                    };
                }
            }
        }
        RunEnd {
            fell: false,
            stopped: None,
            time: phys.time,
        }
    }
}

/// Runs `sc` to its end with `controller` (any [`Controller`]: CFC, the joint baseline, a
/// researcher's own), recording the run's figures and time series, and showing every tick
/// and event to `observer` too.
///
/// ```
/// use climb::control::{Command, Controller, State};
/// use climb::sim::{simulate, NoObserver, Scenario};
/// /// Motors off: the robot hangs on its holds and sags.
/// struct Limp;
/// impl Controller for Limp {
///     fn step(&mut self, _: &State, cmd: &mut Command) {
///         cmd.tau.fill(0.0);
///         cmd.demand.fill(0.0);
///     }
///     fn name(&self) -> &'static str { "limp" }
/// }
/// let sc = Scenario::from_file("scenarios/free_flyer_chimney.yaml")?;
/// let r = simulate(&sc, &mut Limp, &mut NoObserver)?;
/// assert_eq!(r.controller, "limp");
/// assert!(!r.completed);
/// # Ok::<(), climb::Error>(())
/// ```
///
/// # Errors
/// Set-up errors of the physics. A diverging simulation is not an error: it stops and says
/// so in [`SimResult::stopped`](super::SimResult::stopped).
pub fn simulate(
    sc: &Scenario,
    controller: &mut dyn Controller,
    observer: &mut dyn Observer,
) -> Result<super::SimResult> {
    let mut sim = Simulation::new(sc)?;
    let mut rec = super::Recorder::new(sc, controller.name());
    let end = sim.run(controller, &mut (&mut rec, observer), f64::INFINITY);
    Ok(rec.finish(sc, &sim.physics, end))
}
