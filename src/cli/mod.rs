//! Subcommands of the `climb` binary (the only user of clap and anyhow).

mod args;
mod check;
mod collide;
mod kinematics;
mod robot;
mod sim;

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

/// [`emit`] with a newline.
fn emit_line(text: &str) -> anyhow::Result<()> {
    emit(&format!("{text}\n"))
}

/// Runs the CLI and returns the process exit code.
pub fn run() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let result = match cli.command {
        Command::Robot(a) => robot::run(a),
        Command::Kinematics(a) => kinematics::run(a),
        Command::Check(a) => check::run(a),
        Command::Collide(a) => collide::run(a),
        Command::Sim(a) => sim::run(a),
    };
    match result {
        Ok(code) => code,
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
            eprintln!("climb: error: {msg}");
            2
        }
    }
}
