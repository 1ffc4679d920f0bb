//! Random URDF trees for property tests: revolute, continuous, prismatic, fixed and mimic
//! joints (mimic chains included), non-unit axes, rotated inertials, and every base kind.

use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::fmt::Write;

/// How the generated tree is attached to the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Root {
    /// No world link: a 6-DoF floating base at the root link.
    Free,
    /// `world` + floating joint.
    FloatingJoint,
    /// `world` + planar joint (axis z).
    Planar,
    /// `world` + fixed joint.
    Fixed,
}

fn r3(rng: &mut ChaCha8Rng, a: f64) -> String {
    format!(
        "{:.6} {:.6} {:.6}",
        rng.random_range(-a..a),
        rng.random_range(-a..a),
        rng.random_range(-a..a)
    )
}

fn inertial(rng: &mut ChaCha8Rng) -> String {
    let m: f64 = rng.random_range(0.1..2.0);
    // Principal moments satisfying the triangle inequality.
    let a: f64 = rng.random_range(0.01..0.1);
    let b: f64 = rng.random_range(0.01..0.1);
    let c: f64 = rng.random_range((a - b).abs() + 0.001..a + b);
    format!(
        "<inertial><origin xyz=\"{}\" rpy=\"{}\"/><mass value=\"{m:.6}\"/>\
         <inertia ixx=\"{a:.6}\" ixy=\"0\" ixz=\"0\" iyy=\"{b:.6}\" iyz=\"0\" izz=\"{c:.6}\"/></inertial>",
        r3(rng, 0.2),
        r3(rng, 3.0)
    )
}

/// A random tree of `n` links with seed `seed`. Returns the URDF text.
pub fn random_urdf(seed: u64, n: usize, root: Root) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"random\">\n");
    if root != Root::Free {
        s.push_str("<link name=\"world\"/>\n");
    }
    // Every link gets an inertial so the mass matrix is positive definite.
    for i in 0..n {
        let _ = writeln!(s, "<link name=\"l{i}\">{}</link>", inertial(&mut rng));
    }
    match root {
        Root::Free => {}
        Root::FloatingJoint => s.push_str(
            "<joint name=\"root\" type=\"floating\"><parent link=\"world\"/><child link=\"l0\"/></joint>\n",
        ),
        Root::Planar => {
            let _ = writeln!(
                s,
                "<joint name=\"root\" type=\"planar\"><origin xyz=\"0.1 -0.2 0.3\" rpy=\"0 0 0.4\"/>\
                 <parent link=\"world\"/><child link=\"l0\"/><axis xyz=\"0 0 1\"/></joint>"
            );
        }
        Root::Fixed => {
            let _ = writeln!(
                s,
                "<joint name=\"root\" type=\"fixed\"><origin xyz=\"{}\" rpy=\"{}\"/>\
                 <parent link=\"world\"/><child link=\"l0\"/></joint>",
                r3(&mut rng, 0.5),
                r3(&mut rng, 1.0)
            );
        }
    }
    let mut movable: Vec<String> = Vec::new();
    for i in 1..n {
        let parent = rng.random_range(0..i);
        let roll: f64 = rng.random();
        let (ty, mimic) = if roll < 0.3 {
            ("revolute", None)
        } else if roll < 0.45 {
            ("continuous", None)
        } else if roll < 0.6 {
            ("prismatic", None)
        } else if roll < 0.8 {
            ("fixed", None)
        } else if !movable.is_empty() {
            let t = movable[rng.random_range(0..movable.len())].clone();
            (
                if rng.random::<f64>() < 0.5 {
                    "revolute"
                } else {
                    "prismatic"
                },
                Some(t),
            )
        } else {
            ("revolute", None)
        };
        let name = format!("j{i}");
        let _ = write!(
            s,
            "<joint name=\"{name}\" type=\"{ty}\"><origin xyz=\"{}\" rpy=\"{}\"/>\
             <parent link=\"l{parent}\"/><child link=\"l{i}\"/>",
            r3(&mut rng, 0.4),
            r3(&mut rng, 3.0)
        );
        if ty != "fixed" {
            // Non-unit axes on purpose.
            let _ = write!(
                s,
                "<axis xyz=\"{:.4} {:.4} {:.4}\"/>",
                rng.random_range(0.2..2.0),
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0)
            );
            let _ = write!(
                s,
                "<limit lower=\"-2\" upper=\"2\" effort=\"{:.3}\" velocity=\"3\"/>",
                rng.random_range(1.0..10.0)
            );
        }
        if let Some(t) = &mimic {
            let _ = write!(
                s,
                "<mimic joint=\"{t}\" multiplier=\"{:.4}\" offset=\"{:.4}\"/>",
                rng.random_range(-2.0..2.0),
                rng.random_range(-0.5..0.5)
            );
        }
        s.push_str("</joint>\n");
        if ty != "fixed" {
            movable.push(name);
        }
    }
    s.push_str("</robot>\n");
    s
}
