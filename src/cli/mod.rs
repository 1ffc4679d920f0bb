//! Subcommands of the `climb` binary (the only user of clap and anyhow).

mod args;
mod check;
mod collide;
mod kinematics;
mod plan;
mod region;
mod robot;
mod sim;
mod stream;
mod sweep;

use clap::{Parser, Subcommand};

/// Multi-limb climbing robots from URDF: limbs, kinematics, stances, control.
#[derive(Parser, Debug)]
#[command(name = "climb", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Describe a robot: base, limbs and their joints, end effectors, mass, warnings.
    Robot(robot::RobotArgs),
    /// Contact positions, Jacobians, CoM and gravity torques at one configuration.
    Kinematics(kinematics::KinematicsArgs),
    /// Can the robot hold this stance? Forces, torques, margins, and why not.
    Check(check::CheckArgs),
    /// Self- and environment collisions of one configuration.
    Collide(collide::CollideArgs),
    /// Simulate a scenario with the CFC or joint-angle controller.
    Sim(sim::SimArgs),
    /// The stance check over a grid or random samples of base pose, holds, friction,
    /// torque limit, external wrench or joint angles, on every core.
    Sweep(sweep::SweepArgs),
    /// The torque-limited and friction-only support regions of a stance (where its centre of
    /// mass may be).
    Region(region::RegionArgs),
    /// Plan a climb over the stance graph: one limb at a time from hold to hold, each
    /// stance held with margin, to a height or a set of holds.
    Plan(plan::PlanArgs),
}

/// Writes `text` to standard output. A closed pipe (`climb … | head`) is not an error: the
/// reader has what it wanted, so the rest of the output is dropped and the command ends with
/// its own status, quietly (as ripgrep and the coreutils do). Any other write error (a full
/// disk) is an error naming what failed (exit 2).
fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(anyhow::anyhow!("cannot write the output to stdout: {e}")),
    }
}

/// The warnings of the command, said when it ends without an error (a failing command says
/// its one error line only, so that scripts can read the cause from stderr as it is).
static WARNINGS: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());

/// Records a warning (printed as `climb: warning: …` on stderr unless the command fails).
fn warn(text: &str) {
    if let Ok(mut w) = WARNINGS.lock() {
        w.push(climb::error::one_line(text));
    }
}

/// `--base auto`: a base pose for `spec` searched from its holds
/// ([`climb::check::find_base`]), a spinner on a TTY meanwhile (none with `json`), and the
/// pose found in a warning.
fn auto_base(
    model: &climb::Model,
    holds: &climb::HoldSet,
    spec: &climb::holds::StanceSpec,
    settings: &climb::check::CheckSettings,
    collision: Option<(
        &climb::collision::CollisionModel,
        &climb::collision::Environment,
    )>,
    json: bool,
) -> anyhow::Result<climb::Stance> {
    use std::io::IsTerminal;
    let spinner = (!json && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new_spinner();
        b.set_message("--base auto: searching a base pose");
        b.enable_steady_tick(std::time::Duration::from_millis(100));
        b
    });
    let found = climb::check::find_base(model, holds, spec, settings, collision);
    if let Some(b) = spinner {
        b.finish_and_clear();
    }
    let found = found?;
    let p = climb::math::pose_from_iso(&found.stance.base);
    warn(&format!(
        "--base auto: base [{}] (x, y, z, roll, pitch, yaw) after {} candidate checks",
        p.map(|v| format!("{v:.4}")).join(", "),
        found.evaluations
    ));
    Ok(found.stance)
}

/// [`emit`] with a newline.
fn emit_line(text: &str) -> anyhow::Result<()> {
    emit(&format!("{text}\n"))
}

/// clap's usage error as one line, like every other error of the command: its message and
/// the items it lists ("the following required arguments were not provided: <HOLDS>"),
/// without the usage block and tips.
fn usage_error_line(e: &clap::Error) -> String {
    if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        return "no command given: one of robot, kinematics, check, collide, sim, sweep, region"
            .into();
    }
    let text = e.render().to_string();
    let parts: Vec<&str> = text
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty() && !l.starts_with("tip:"))
        .collect();
    let line = parts.join(" ");
    line.strip_prefix("error: ").unwrap_or(&line).to_string()
}

/// Runs the CLI and returns the process exit code.
pub fn run() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if !e.use_stderr() => {
            // --help, --version: clap's text on stdout.
            let _ = e.print();
            return 0;
        }
        Err(e) => {
            let line = climb::error::one_line(&usage_error_line(&e));
            eprintln!("climb: error: {line} (see --help)");
            return 2;
        }
    };
    let result = match cli.command {
        Command::Robot(a) => robot::run(a),
        Command::Kinematics(a) => kinematics::run(a),
        Command::Check(a) => check::run(a),
        Command::Collide(a) => collide::run(a),
        Command::Sim(a) => sim::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Region(a) => region::run(a),
        Command::Plan(a) => plan::run(a),
    };
    match result {
        Ok(code) => {
            if let Ok(w) = WARNINGS.lock() {
                for line in w.iter() {
                    eprintln!("climb: warning: {line}");
                }
            }
            code
        }
        Err(e) => {
            // The chain of causes, each said once (a library error often already names
            // its source: "…: cannot read: Is a directory").
            let mut msg = e.to_string();
            for cause in e.chain().skip(1) {
                let c = cause.to_string();
                if !msg.contains(&c) {
                    msg = format!("{msg}: {c}");
                }
            }
            eprintln!("climb: error: {}", climb::error::one_line(&msg));
            2
        }
    }
}
