//! A proposed virtual layout (`vjoint suggest`): the fewest virtual joints that restore full
//! rank at every singular family [`crate::singular::analyse`] finds, with the paper's reasoning.
//!
//! # Rules
//!
//! - **Kind**: a family that loses a position gets a prismatic joint, one that loses an
//!   orientation a revolute joint (Oetomo, Ang & Lim, section 4: prismatic joints for the
//!   elbow and head, a revolute joint on the wrist).
//! - **Where**: the lost axis (base frame) is expressed in the frame of the base and of every
//!   link that carries the control point, at every configuration found in the family. Where it
//!   is the same axis at all of them, one joint along it in that frame covers the whole family
//!   (the planar arm's stretched family: along link 2, as in the paper's Figure 1). The base is
//!   preferred, then the link nearest the base. Where no frame holds the axis fixed, prismatic
//!   joints on the base along the principal directions of the lost axes (up to three, the
//!   paper's `v1 v2 v3`). A revolute joint's axis passes through the control point.
//! - **Sharing**: joints of the same kind on the same link along the same axis are one joint,
//!   and a family that the joints of its kind proposed for the families before it already
//!   cover well (the augmented smallest singular value at least a tenth of the Jacobian's
//!   scale at every configuration found) gets no joint of its own.
//! - **Inertia and stiffness** (the rules documented in `generated/robots/puma560.toml`): a
//!   prismatic joint twice the arm's link mass (the PUMA: 2 x 23.45 kg -> 50 kg), a revolute
//!   joint five times the largest reflected rotor inertia of the joints it rides before (the
//!   PUMA's wrist: 5 x 0.21 -> 1 kg m^2; without rotor inertias, the links past it at a 0.1 m
//!   radius of gyration), both rounded to one significant figure; stiffness
//!   `inertia * (100 rad/s)^2`, damping critical (the default).
//! - **Check**: the augmented spec is parsed and its augmented task Jacobian's smallest
//!   singular value is computed at every configuration of every family; a family still rank
//!   deficient gets base prismatic joints (position) or revolute joints on the control point's
//!   link (orientation) along its principal lost axes, and is checked again.

use vjoint_model::{Attachment, ChainJoint, JointKind, Model, VirtualJoint};
use vjoint_reference::kinematics::forward_kinematics;

use crate::singular::{Analysis, Family, Loss};
use crate::spectrum::{smallest_singular, symmetric_eigen};

/// One proposed virtual joint.
#[derive(Clone, Debug, PartialEq)]
pub struct ProposedJoint {
    /// Its name (`v1`, ...; not used by a real joint).
    pub name: String,
    /// Prismatic (a lost position) or revolute (a lost orientation).
    pub kind: JointKind,
    /// The link it rides on.
    pub after: Attachment,
    /// Unit axis in that link's frame.
    pub axis: [f64; 3],
    /// A point on the axis in that link's frame (revolute: the control point).
    pub origin: [f64; 3],
    /// Its diagonal entry of M.
    pub inertia: f64,
    /// Stiffness of the null-space potential.
    pub stiffness: f64,
    /// Indices into [`Proposal::analysis`]'s families that it covers.
    pub families: Vec<usize>,
    /// Why it is there (one sentence).
    pub reason: String,
}

/// The proposal and its check.
#[derive(Clone, Debug)]
pub struct Proposal {
    /// The singular families of the real arm.
    pub analysis: Analysis,
    /// The proposed virtual joints.
    pub joints: Vec<ProposedJoint>,
    /// The augmented spec (the input's text, its virtual joints replaced by the proposal).
    pub spec: String,
    /// The augmented model parsed from [`Proposal::spec`].
    pub model: Model,
    /// Per family: the smallest augmented singular value over its configurations.
    pub augmented_sigma: Vec<f64>,
    /// Per family: covered (augmented smallest singular value above zero everywhere found).
    pub covered: Vec<bool>,
}

impl Proposal {
    /// Whether the proposed layout restores rank at every family.
    pub fn covers_all(&self) -> bool {
        self.covered.iter().all(|&c| c)
    }
}

type M3 = [[f64; 3]; 3];

fn rot_t_mul(r: &M3, v: [f64; 3]) -> [f64; 3] {
    [
        r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
        r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
        r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2],
    ]
}

fn frame(plain: &Model, a: Attachment, q: &[f64]) -> (M3, [f64; 3], [f64; 3]) {
    let k = forward_kinematics(plain, q);
    let (r, t) = match a {
        Attachment::Base => (
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            [0.0; 3],
        ),
        Attachment::Joint(i) => (k.link_frames[i].rotation, k.link_frames[i].translation),
    };
    (r, t, k.control_point)
}

/// Principal directions of a set of unit vectors (sign-free): eigenvectors of `sum d d^T` with
/// eigenvalue above `1e-6` of the trace, largest first.
fn principal(ds: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let mut s = vec![vec![0.0; 3]; 3];
    for d in ds {
        for i in 0..3 {
            for j in 0..3 {
                s[i][j] += d[i] * d[j];
            }
        }
    }
    let trace = s[0][0] + s[1][1] + s[2][2];
    let (l, v) = symmetric_eigen(&s);
    (0..l.len())
        .rev()
        .filter(|&k| l[k] > 1e-6 * trace)
        .map(|k| clean([v[0][k], v[1][k], v[2][k]]))
        .collect()
}

/// Unit vector with tiny components zeroed and the largest component positive.
fn clean(mut a: [f64; 3]) -> [f64; 3] {
    for x in a.iter_mut() {
        if x.abs() < 1e-6 {
            *x = 0.0;
        }
    }
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    if n > 0.0 {
        a.iter_mut().for_each(|x| *x /= n);
    }
    let big = a
        .iter()
        .copied()
        .max_by(|x, y| x.abs().total_cmp(&y.abs()))
        .unwrap_or(1.0);
    if big < 0.0 {
        a.iter_mut().for_each(|x| *x = -*x);
    }
    for x in a.iter_mut() {
        if (x.abs() - 1.0).abs() < 1e-12 {
            *x = x.signum();
        }
        if *x == 0.0 {
            *x = 0.0; // no -0
        }
    }
    a
}

fn round_sig(x: f64) -> f64 {
    if x <= 0.0 || !x.is_finite() {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    (x / p).round() * p
}

fn parallel(a: [f64; 3], b: [f64; 3]) -> bool {
    let d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    (d.abs() - 1.0).abs() < 1e-9
}

/// The links that carry the control point (base first).
fn attachments(model: &Model) -> Vec<Attachment> {
    let last = match model.control_point.frame {
        Attachment::Base => return vec![Attachment::Base],
        Attachment::Joint(k) => k,
    };
    std::iter::once(Attachment::Base)
        .chain((0..=last).map(Attachment::Joint))
        .collect()
}

fn inertia_rule(model: &Model, kind: JointKind, after: Attachment) -> (f64, String) {
    let first = match after {
        Attachment::Base => 0,
        Attachment::Joint(i) => i + 1,
    };
    match kind {
        JointKind::Prismatic => {
            let m: f64 = model.joints.iter().map(|j| j.link.mass).sum();
            let v = round_sig(2.0 * m);
            (
                v,
                format!("twice the arm's link mass (2 x {m:.4} kg), to one figure"),
            )
        }
        JointKind::Revolute => {
            let rotor = model.joints[first.min(model.n_real())..]
                .iter()
                .map(|j| j.rotor_inertia)
                .fold(0.0, f64::max);
            if rotor > 0.0 {
                (
                    round_sig(5.0 * rotor),
                    format!(
                        "five times the largest reflected rotor inertia past it (5 x {rotor:.4} kg m^2), to one figure"
                    ),
                )
            } else {
                let m: f64 = model.joints[first.min(model.n_real())..]
                    .iter()
                    .map(|j| j.link.mass)
                    .sum();
                (
                    round_sig(5.0 * m * 0.01).max(1e-3),
                    format!(
                        "no rotor inertias in the spec: five times the {m:.4} kg of links past it at a 0.1 m radius of gyration, to one figure"
                    ),
                )
            }
        }
    }
}

fn describe(model: &Model, a: Attachment) -> String {
    match a {
        Attachment::Base => "base".to_string(),
        Attachment::Joint(i) => model.joints[i].name.clone(),
    }
}

/// The plain arm with `extra` virtual joints (chain: base ones first, then each real joint
/// followed by the ones on its link).
fn with_virtual(plain: &Model, extra: &[VirtualJoint]) -> Model {
    let mut chain: Vec<ChainJoint> = Vec::new();
    let on = |a: Attachment, chain: &mut Vec<ChainJoint>| {
        for (k, v) in extra.iter().enumerate() {
            if v.after == a {
                chain.push(ChainJoint::Virtual(k));
            }
        }
    };
    on(Attachment::Base, &mut chain);
    for i in 0..plain.n_real() {
        chain.push(ChainJoint::Real(i));
        on(Attachment::Joint(i), &mut chain);
    }
    Model {
        virtual_joints: extra.to_vec(),
        chain,
        ..plain.clone()
    }
}

fn candidate(kind: JointKind, after: Attachment, axis: [f64; 3], origin: [f64; 3]) -> VirtualJoint {
    VirtualJoint {
        name: "candidate".to_string(),
        kind,
        after,
        axis,
        origin,
        inertia: 1.0,
        stiffness: 0.0,
        damping: 0.0,
    }
}

/// The smallest augmented singular value over the family's configurations with `extra` added.
fn score(plain: &Model, family: &Family, extra: &[VirtualJoint]) -> f64 {
    let m = with_virtual(plain, extra);
    family
        .points
        .iter()
        .map(|p| {
            let qa = m.augment(&p.q, 0.0);
            smallest_singular(&vjoint_reference::to_rows(
                &vjoint_reference::task_jacobian(&m, &qa),
            ))
            .0
        })
        .fold(f64::INFINITY, f64::min)
}

/// Where and how a virtual joint sits.
#[derive(Clone, Copy, Debug)]
struct Place {
    kind: JointKind,
    after: Attachment,
    axis: [f64; 3],
    origin: [f64; 3],
}

/// One joint for a family and whether its axis is fixed in that frame, or `None` when no
/// single joint covers every configuration found.
fn placement(
    plain: &Model,
    family: &Family,
    kind: JointKind,
    margin: f64,
) -> Option<(Place, bool)> {
    let mut best: Option<(f64, Place)> = None;
    let lin: Vec<usize> = (0..plain.task_rows.len())
        .filter(|&r| plain.task_rows[r].index() < 3)
        .collect();
    let ang: Vec<usize> = (0..plain.task_rows.len())
        .filter(|&r| plain.task_rows[r].index() >= 3)
        .collect();
    let part = |u: &[f64], rows: &[usize]| {
        let mut a = [0.0; 3];
        for &r in rows {
            a[plain.task_rows[r].index() % 3] = u[r];
        }
        a
    };
    for a in attachments(plain) {
        let mut axes_ds = Vec::new();
        let mut task_ds = Vec::new();
        let mut origin = [0.0; 3];
        for (k, p) in family.points.iter().enumerate() {
            let (r, t, cp) = frame(plain, a, &p.q);
            axes_ds.push(rot_t_mul(&r, p.lost_axis));
            let rows = if kind == JointKind::Prismatic {
                &lin
            } else {
                &ang
            };
            task_ds.push(rot_t_mul(&r, part(&p.lost_direction, rows)));
            if k == 0 {
                origin = rot_t_mul(&r, [cp[0] - t[0], cp[1] - t[1], cp[2] - t[2]]);
            }
        }
        let origin = origin.map(|x| if x.abs() < 1e-9 { 0.0 } else { x });
        let fixed = principal(&axes_ds);
        let mut tries: Vec<([f64; 3], bool)> = Vec::new();
        if let Some(&ax) = fixed.first() {
            tries.push((ax, fixed.len() == 1));
        }
        if let Some(&ax) = principal(&task_ds).first() {
            tries.push((ax, false));
        }
        for (axis, is_fixed) in tries {
            let sc = score(plain, family, &[candidate(kind, a, axis, origin)]);
            // A fixed axis on the base-most link wins outright.
            let place = Place {
                kind,
                after: a,
                axis,
                origin,
            };
            if is_fixed && sc >= margin {
                return Some((place, true));
            }
            if sc >= margin && best.as_ref().is_none_or(|b| sc > b.0) {
                best = Some((sc, place));
            }
        }
    }
    best.map(|(_, place)| (place, false))
}

/// Remove the `[[virtual_joints]]` tables (and the comments right above a following one) and
/// insert `tables` before `[control_point]` (and its comments).
pub fn splice(src: &str, tables: &str) -> String {
    let lines: Vec<&str> = src.lines().collect();
    let mut out: Vec<&str> = Vec::new();
    let mut in_virtual = false;
    let mut pending: Vec<&str> = Vec::new();
    for &line in &lines {
        let t = line.trim_start();
        if t.starts_with('[') {
            let is_virtual = t.starts_with("[[virtual_joints]]");
            if in_virtual && !is_virtual {
                out.append(&mut pending);
            }
            pending.clear();
            in_virtual = is_virtual;
            if in_virtual {
                // Drop the comment lines right above a virtual joint table: they describe it.
                while out.last().is_some_and(|l| l.trim_start().starts_with('#')) {
                    out.pop();
                }
                continue;
            }
        } else if in_virtual {
            if t.starts_with('#') || t.is_empty() {
                pending.push(line);
            } else {
                pending.clear();
            }
            continue;
        }
        out.push(line);
    }
    if !in_virtual {
        out.append(&mut pending);
    }
    let at = out
        .iter()
        .position(|l| l.trim_start().starts_with("[control_point]"))
        .map(|mut k| {
            while k > 0 && out[k - 1].trim_start().starts_with('#') {
                k -= 1;
            }
            k
        })
        .unwrap_or(out.len());
    let mut s = out[..at].join("\n");
    if !s.is_empty() && !s.ends_with("\n\n") {
        s.push_str(if s.ends_with('\n') { "\n" } else { "\n\n" });
    }
    s.push_str(tables);
    s.push('\n');
    s.push_str(&out[at..].join("\n"));
    s.push('\n');
    s
}

fn fmt(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains('.') || s.contains('e') {
        s
    } else {
        format!("{s}.0")
    }
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().chain(c).collect())
        .unwrap_or_default()
}

fn table(model: &Model, j: &ProposedJoint, families: &[Family]) -> String {
    let covers: Vec<String> = j
        .families
        .iter()
        .map(|&f| format!("{} ({})", families[f].label, families[f].condition))
        .collect();
    let mut s = format!(
        "# {}: proposed by `vjoint suggest`; covers the {} famil{}.\n# {}.\n",
        j.name,
        covers.join(", "),
        if covers.len() == 1 { "y" } else { "ies" },
        capitalised(&j.reason)
    );
    s.push_str("[[virtual_joints]]\n");
    s.push_str(&format!("name = \"{}\"\n", j.name));
    s.push_str(&format!("kind = \"{}\"\n", j.kind.as_str()));
    s.push_str(&format!("after = \"{}\"\n", describe(model, j.after)));
    s.push_str(&format!(
        "axis = [{}, {}, {}]\n",
        fmt(j.axis[0]),
        fmt(j.axis[1]),
        fmt(j.axis[2])
    ));
    if j.kind == JointKind::Revolute {
        s.push_str(&format!(
            "origin = [{}, {}, {}]\n",
            fmt(j.origin[0]),
            fmt(j.origin[1]),
            fmt(j.origin[2])
        ));
    }
    s.push_str(&format!("inertia = {}\n", fmt(j.inertia)));
    s.push_str(&format!("stiffness = {}\n", fmt(j.stiffness)));
    s
}

fn free_name(model: &Model, taken: &[ProposedJoint]) -> String {
    (1..)
        .map(|k| format!("v{k}"))
        .find(|n| !model.joints.iter().any(|j| j.name == *n) && !taken.iter().any(|t| t.name == *n))
        .unwrap_or_default()
}

fn push_joint(
    plain: &Model,
    joints: &mut Vec<ProposedJoint>,
    family: usize,
    place: Place,
    reason: String,
) {
    let Place {
        kind,
        after,
        axis,
        origin,
    } = place;
    if let Some(j) = joints
        .iter_mut()
        .find(|j| j.kind == kind && j.after == after && parallel(j.axis, axis))
    {
        if !j.families.contains(&family) {
            j.families.push(family);
        }
        return;
    }
    let (inertia, why) = inertia_rule(plain, kind, after);
    joints.push(ProposedJoint {
        name: free_name(plain, joints),
        kind,
        after,
        axis,
        origin: origin.map(|x| (x * 1e12).round() / 1e12),
        inertia,
        stiffness: round_sig(inertia * 1.0e4),
        families: vec![family],
        reason: format!("{reason}; inertia {why}; stiffness inertia * (100 rad/s)^2"),
    });
}

/// The joints of `so_far` (indices into it) a family they already cover is credited to: the
/// joints that cover it alone, else those it needs (without which the rest fall below
/// `margin`), else all of them.
fn credit_shared(
    plain: &Model,
    family: &Family,
    so_far: &[VirtualJoint],
    margin: f64,
) -> Vec<usize> {
    let alone: Vec<usize> = (0..so_far.len())
        .filter(|&k| score(plain, family, &so_far[k..=k]) >= margin)
        .collect();
    if !alone.is_empty() {
        return alone;
    }
    let needed: Vec<usize> = (0..so_far.len())
        .filter(|&k| {
            let rest: Vec<VirtualJoint> = so_far
                .iter()
                .enumerate()
                .filter(|&(i, _)| i != k)
                .map(|(_, v)| v.clone())
                .collect();
            score(plain, family, &rest) < margin
        })
        .collect();
    if !needed.is_empty() {
        needed
    } else {
        (0..so_far.len()).collect()
    }
}

/// Step 1 for family `fi`: credit it to the joints of its kind proposed so far if they
/// already cover it well (fewest joints), else place a joint of its own (a frame that holds
/// the lost axis fixed, or the best axis of a frame), else the paper's fallback of base
/// prismatic joints along the principal lost directions.
fn propose_for_family(
    plain: &Model,
    joints: &mut Vec<ProposedJoint>,
    fi: usize,
    family: &Family,
    scale: f64,
) {
    let kind = match family.loss {
        Loss::Position => JointKind::Prismatic,
        Loss::Orientation => JointKind::Revolute,
    };
    let what = match kind {
        JointKind::Prismatic => "position",
        JointKind::Revolute => "orientation",
    };
    let margin = 1e-3 * scale;
    // Fewest joints: a family that the joints of its kind proposed so far already cover
    // well (smallest augmented singular value at least a tenth of the scale at every
    // configuration found) gets none of its own.
    let so_far: Vec<VirtualJoint> = joints
        .iter()
        .filter(|j| j.kind == kind)
        .map(|j| candidate(j.kind, j.after, j.axis, j.origin))
        .collect();
    let shared = 0.1 * scale;
    if !so_far.is_empty() && score(plain, family, &so_far) >= shared {
        let index: Vec<usize> = (0..joints.len())
            .filter(|&k| joints[k].kind == kind)
            .collect();
        for k in credit_shared(plain, family, &so_far, shared) {
            joints[index[k]].families.push(fi);
        }
        return;
    }
    match placement(plain, family, kind, margin) {
        Some((place, fixed)) => {
            let after = place.after;
            let reason = if fixed {
                format!(
                    "the lost {what} axis is fixed in the frame of {} at every configuration found",
                    describe(plain, after)
                )
            } else {
                format!(
                    "no frame holds the lost {what} axis fixed; along this axis of {} it restores rank at every configuration found",
                    describe(plain, after)
                )
            };
            push_joint(plain, joints, fi, place, reason);
        }
        None => {
            // The paper's fallback: base prismatic joints along the principal directions.
            let ds: Vec<[f64; 3]> = family.points.iter().map(|p| p.lost_axis).collect();
            for axis in principal(&ds) {
                push_joint(
                    plain,
                    joints,
                    fi,
                    Place {
                        kind: JointKind::Prismatic,
                        after: Attachment::Base,
                        axis,
                        origin: [0.0; 3],
                    },
                    format!(
                        "no single joint covers this family: a principal direction of its lost {what} axes"
                    ),
                );
            }
        }
    }
}

/// The augmented spec a layout gives, loaded and checked.
struct LayoutCheck {
    spec: String,
    model: Model,
    augmented_sigma: Vec<f64>,
    covered: Vec<bool>,
}

/// Step 2: write `joints` into the spec text, load it, and measure the augmented smallest
/// singular value at every configuration of every family (covered: at least `zero`).
fn check_layout(
    plain: &Model,
    src: &str,
    file: &str,
    joints: &[ProposedJoint],
    analysis: &Analysis,
) -> Result<LayoutCheck, String> {
    let tables: Vec<String> = joints
        .iter()
        .map(|j| table(plain, j, &analysis.families))
        .collect();
    let spec = splice(src, &tables.join("\n"));
    let checked = vjoint_model::from_toml_str(&spec, file).map_err(|e| {
        let lines: Vec<String> = e.errors.iter().map(|d| d.to_string()).collect();
        format!(
            "{file}: error: suggest: the augmented spec does not load:\n{}",
            lines.join("\n")
        )
    })?;
    let augmented = checked.model;
    let mut sigmas = Vec::new();
    let mut covered = Vec::new();
    for family in &analysis.families {
        let s = family
            .points
            .iter()
            .map(|p| {
                let qa = augmented.augment(&p.q, 0.0);
                let j =
                    vjoint_reference::to_rows(&vjoint_reference::task_jacobian(&augmented, &qa));
                smallest_singular(&j).0
            })
            .fold(f64::INFINITY, f64::min);
        covered.push(s >= analysis.zero);
        sigmas.push(s);
    }
    Ok(LayoutCheck {
        spec,
        model: augmented,
        augmented_sigma: sigmas,
        covered,
    })
}

/// Step 3, for a family the first layout left rank deficient: joints along the principal
/// lost axes in the frame that carries them (base prismatic for a position loss, revolute on
/// the control point's frame for an orientation loss).
fn repair_family(plain: &Model, joints: &mut Vec<ProposedJoint>, fi: usize, family: &Family) {
    let (kind, after) = match family.loss {
        Loss::Position => (JointKind::Prismatic, Attachment::Base),
        Loss::Orientation => (JointKind::Revolute, plain.control_point.frame),
    };
    let mut ds = Vec::new();
    let mut origin = [0.0; 3];
    for (k, p) in family.points.iter().enumerate() {
        let (r, t, cp) = frame(plain, after, &p.q);
        ds.push(rot_t_mul(&r, p.lost_axis));
        if k == 0 {
            origin = rot_t_mul(&r, [cp[0] - t[0], cp[1] - t[1], cp[2] - t[2]]);
        }
    }
    for axis in principal(&ds) {
        push_joint(
            plain,
            joints,
            fi,
            Place {
                kind,
                after,
                axis,
                origin,
            },
            "the first placement left this family rank deficient: a principal lost axis"
                .to_string(),
        );
    }
}

/// Propose a virtual layout for the real arm of `model` (spec text `src`, its file name
/// `file` for messages) from the families of `analysis`: a joint per family unless the ones
/// so far cover it (`propose_for_family`), the augmented spec written and checked
/// (`check_layout`), and one round of repair for a family left rank deficient
/// (`repair_family`).
pub fn suggest(
    model: &Model,
    src: &str,
    file: &str,
    analysis: Analysis,
) -> Result<Proposal, String> {
    let plain = model.without_virtual_joints();
    let mut joints: Vec<ProposedJoint> = Vec::new();
    for (fi, family) in analysis.families.iter().enumerate() {
        propose_for_family(&plain, &mut joints, fi, family, analysis.scale);
    }
    let mut round = 0;
    loop {
        let check = check_layout(&plain, src, file, &joints, &analysis)?;
        let missing: Vec<usize> = (0..check.covered.len())
            .filter(|&k| !check.covered[k])
            .collect();
        if missing.is_empty() || round >= 1 {
            return Ok(Proposal {
                analysis,
                joints,
                spec: check.spec,
                model: check.model,
                augmented_sigma: check.augmented_sigma,
                covered: check.covered,
            });
        }
        round += 1;
        for fi in missing {
            repair_family(&plain, &mut joints, fi, &analysis.families[fi]);
        }
    }
}
