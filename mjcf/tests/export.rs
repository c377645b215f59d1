//! The exporter on the shipped arms and on a spec MuJoCo could not take as is. MuJoCo itself
//! checks the numbers (python/tests/test_mujoco.py: M, bias forces and the site Jacobian equal
//! the reference at 100 configurations of every shipped arm).

use vjoint_model::ChainJoint;

fn robot(name: &str) -> vjoint_model::Model {
    let path = format!(
        "{}/../generated/robots/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    vjoint_model::load(path).unwrap().model
}

/// Every shipped arm exports: one joint and one motor per real joint, no virtual joint, one
/// control-point site.
#[test]
fn shipped_arms_export_their_real_joints() {
    for name in ["puma560", "ur5e", "panda", "planar2"] {
        let model = robot(name);
        let xml = vjoint_mjcf::export(&model).unwrap();
        assert_eq!(
            xml.matches("<joint name=").count(),
            model.n_real(),
            "{name}"
        );
        assert_eq!(xml.matches("<motor ").count(), model.n_real(), "{name}");
        assert_eq!(xml.matches("<site name=\"control_point\"").count(), 1);
        for (k, j) in model.chain.iter().enumerate() {
            if let ChainJoint::Virtual(_) = j {
                let vname = model.joint_name(model.chain[k]);
                assert!(
                    !xml.contains(&format!("name=\"{vname}\"")),
                    "{name}: {vname}"
                );
            }
        }
    }
}

/// A massless link that does not turn about a fixed line cannot be given a mass without
/// changing the dynamics: a one-line error naming the joint and the field.
#[test]
fn a_massless_distal_link_is_refused() {
    let src = r#"
name = "two"
dh = "standard"
[[joints]]
name = "q1"
kind = "revolute"
a = 1.0
[joints.link]
mass = 1.0
com = [-0.5, 0.0, 0.0]
inertia = { xx = 0.01, yy = 0.08, zz = 0.08 }
[[joints]]
name = "q2"
kind = "revolute"
a = 1.0
alpha = 1.0
[joints.link]
mass = 0.0
com = [0.0, 0.0, 0.0]
[control_point]
frame = "q2"
[task]
rows = ["x", "y"]
"#;
    let model = vjoint_model::from_toml_str(src, "two.toml").unwrap().model;
    let err = vjoint_mjcf::export(&model).unwrap_err();
    assert!(err.message.contains("\"q2\": joints.link.mass"), "{err}");
    assert!(!err.message.contains('\n'));
}
