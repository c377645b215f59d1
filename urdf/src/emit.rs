//! The spec's TOML text, written by hand so that it reads like the shipped specs: inline tables
//! for `origin`, `limits` and `inertia`, a comment per joint saying what was folded and merged.

use std::fmt::Write as _;

use crate::{ImportedRobot, JointKind};

/// A float as TOML: the shortest text that reads back to the same `f64`.
pub(crate) fn float(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    // Rust's `Debug` for f64 is the shortest round-trip form and always has a `.` or an
    // exponent (`1.0`, `0.089159`, `1e-5`), all valid TOML floats.
    format!("{x:?}")
}

fn vec3(v: &[f64; 3]) -> String {
    format!("[{}, {}, {}]", float(v[0]), float(v[1]), float(v[2]))
}

/// A TOML basic string.
pub(crate) fn string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// One line of a comment: no line breaks inside.
fn comment(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

fn plural(names: &[String]) -> &'static str {
    if names.len() == 1 { "" } else { "s" }
}

fn list(names: &[String]) -> String {
    comment(&names.join(", "))
}

pub(crate) fn spec_toml(r: &ImportedRobot, file: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Imported by `vjoint import` from {} (URDF robot {:?}): base link {:?}, tip link {:?}.",
        comment(file),
        comment(&r.urdf_name),
        comment(&r.base_link),
        comment(&r.tip_link)
    );
    s.push_str(
        "# Each joint: `origin` is the fixed transform from the previous joint's frame (the base\n\
         # link's for the first) to this joint's, R = Rz(yaw) Ry(pitch) Rx(roll); the joint then\n\
         # turns about (or slides along) `axis`. Each link's mass, com and inertia (about the com)\n\
         # are in its joint's frame.\n",
    );
    if !r.dropped_links.is_empty() {
        let _ = writeln!(s, "# Not moving, left out: {}.", list(&r.dropped_links));
    }
    let _ = writeln!(s, "name = {}", string(&r.name));
    s.push_str("placement = \"urdf\"\n");
    let _ = writeln!(s, "gravity = {}", vec3(&r.gravity));
    for j in &r.joints {
        s.push('\n');
        s.push_str("[[joints]]\n");
        if j.continuous {
            s.push_str("# URDF continuous joint: no position limit.\n");
        }
        if !j.folded_joints.is_empty() {
            let _ = writeln!(
                s,
                "# origin folds the fixed joint{} {}.",
                plural(&j.folded_joints),
                list(&j.folded_joints)
            );
        }
        let _ = writeln!(s, "name = {}", string(&j.name));
        let kind = match j.kind {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        };
        let _ = writeln!(s, "kind = \"{kind}\"");
        let _ = writeln!(
            s,
            "origin = {{ xyz = {}, rpy = {} }}",
            vec3(&j.origin.xyz),
            vec3(&j.origin.rpy)
        );
        let _ = writeln!(s, "axis = {}", vec3(&j.axis));
        let mut lim = Vec::new();
        if let Some([lo, hi]) = j.limits.position {
            lim.push(format!("position = [{}, {}]", float(lo), float(hi)));
        }
        if let Some(v) = j.limits.velocity {
            lim.push(format!("velocity = {}", float(v)));
        }
        if let Some(e) = j.limits.effort {
            lim.push(format!("effort = {}", float(e)));
        }
        if !lim.is_empty() {
            let _ = writeln!(s, "limits = {{ {} }}", lim.join(", "));
        }
        s.push_str("[joints.link]\n");
        if j.link.links.len() > 1 {
            let _ = writeln!(s, "# merges the links {}.", list(&j.link.links));
        }
        if !j.link.welded_joints.is_empty() {
            let _ = writeln!(
                s,
                "# welds the joint{} {} at zero.",
                plural(&j.link.welded_joints),
                list(&j.link.welded_joints)
            );
        }
        let _ = writeln!(s, "mass = {}", float(j.link.mass));
        let _ = writeln!(s, "com = {}", vec3(&j.link.com));
        let i = &j.link.inertia;
        let _ = writeln!(
            s,
            "inertia = {{ xx = {}, yy = {}, zz = {}, xy = {}, xz = {}, yz = {} }}",
            float(i[0][0]),
            float(i[1][1]),
            float(i[2][2]),
            float(i[0][1]),
            float(i[0][2]),
            float(i[1][2])
        );
    }
    s.push('\n');
    s.push_str("[control_point]\n");
    let cp = &r.control_point;
    if !cp.folded_joints.is_empty() {
        let _ = writeln!(
            s,
            "# the tip link's frame, through the fixed joint{} {}.",
            plural(&cp.folded_joints),
            list(&cp.folded_joints)
        );
    }
    let _ = writeln!(s, "frame = {}", string(&cp.frame));
    let _ = writeln!(s, "offset = {}", vec3(&cp.offset));
    let _ = writeln!(s, "rpy = {}", vec3(&cp.rpy));
    s
}

#[cfg(test)]
mod tests {
    #[test]
    fn floats_and_strings_are_toml() {
        assert_eq!(super::float(1.0), "1.0");
        assert_eq!(super::float(-0.0), "0.0");
        assert_eq!(super::float(1e-5), "1e-5");
        assert_eq!(super::string("a\"b\\c\n"), "\"a\\\"b\\\\c\\u000A\"");
    }
}
