//! Spatial (6-D) quantities of the augmented chain in base coordinates, shared by CRBA, RNEA
//! and `Jdot qd`: joint motion subspaces and link spatial inertias (Featherstone 2008, ch. 2).
//!
//! Spatial vectors are Plücker coordinates `[angular; linear]` about the base origin.

use vjoint_model::{ChainJoint, JointKind, Model};

use crate::kinematics::{Kinematics, link_inertia_base};
use crate::math::{M6, V6, cross, spatial_inertia};

/// Motion subspace `S_k` of every chain joint in base coordinates: revolute about unit `a`
/// through `o`: `[a; o x a]`; prismatic along `a`: `[0; a]`. Length `n + v`.
pub(crate) fn motion_subspaces(kin: &Kinematics) -> Vec<V6> {
    kin.axes
        .iter()
        .map(|ax| match ax.kind {
            JointKind::Revolute => {
                let l = cross(ax.point, ax.axis);
                [ax.axis[0], ax.axis[1], ax.axis[2], l[0], l[1], l[2]]
            }
            JointKind::Prismatic => [0.0, 0.0, 0.0, ax.axis[0], ax.axis[1], ax.axis[2]],
        })
        .collect()
}

/// Spatial inertia (about the base origin, base coordinates) of the body carried by each chain
/// entry: link `i` for real joint `i`, `None` for a (massless) virtual joint. Length `n + v`.
pub(crate) fn body_inertias(model: &Model, kin: &Kinematics) -> Vec<Option<M6>> {
    model
        .chain
        .iter()
        .map(|c| match *c {
            ChainJoint::Real(i) => {
                let link = &model.joints[i].link;
                let com = kin.link_frames[i].transform_point(link.com);
                let ic = link_inertia_base(model, kin, i);
                Some(spatial_inertia(link.mass, com, &ic))
            }
            ChainJoint::Virtual(_) => None,
        })
        .collect()
}
