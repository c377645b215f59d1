//! The stability margins through the release binary: `vjoint check` prints the margins of
//! every controller's defaults on the spec's arm at the 1 ms control period, and warns about a
//! default that breaks its bound; `vjoint simulate` refuses a scenario whose override breaks
//! one, in one line naming the file, the field and the bound (exit 2).

mod cli_support;
use cli_support::{scratch, text, vjoint};

use std::path::Path;

/// The line of `controller` in the margins block.
fn margins_line<'a>(out: &'a str, controller: &str) -> &'a str {
    let block = out
        .split("stability margins of the controllers' defaults at the 1 ms control period")
        .nth(1)
        .unwrap_or_else(|| panic!("no margins block:\n{out}"));
    block
        .lines()
        .find(|l| l.trim_start().starts_with(&format!("{controller} ")))
        .unwrap_or_else(|| panic!("no line for {controller}:\n{out}"))
}

/// On the shipped PUMA every default holds; the tightest of the torque controllers is the
/// rate guard, braking at 400 1/s (`gain dt = 0.4` against 1, the runtime's documented
/// default), and of the rate controllers the cascade's separation, `K = 20 1/s` at half the
/// velocity loop's 40 rad/s (at its bound by design).
#[test]
fn check_prints_the_margins_of_the_defaults() {
    let o = vjoint(&["check", "generated/robots/puma560.toml"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    for c in [
        "virtual-osc",
        "virtual-rrc",
        "plain-osc",
        "dls",
        "dls-adaptive",
        "sdr",
    ] {
        let line = margins_line(&out, c);
        assert!(line.contains(" hold; tightest "), "{line}");
    }
    let osc = margins_line(&out, "virtual-osc");
    assert!(
        osc.contains("rate guard: gain dt = 0.400 against 1"),
        "{osc}"
    );
    let rrc = margins_line(&out, "virtual-rrc");
    assert!(
        rrc.contains("tightest return_rate_cap:") && rrc.contains("= 150.000 against 150"),
        "{rrc}"
    );
    assert!(
        !text(&o.stderr).contains("warning: controllers"),
        "{}",
        text(&o.stderr)
    );
}

/// The wrist's virtual joint (v4, inertia 1 kg m^2 of its own on a light wrist) a thousand
/// times stiffer than the spec's: `k / M_vv` about 1e7 1/s^2 is `kp dt^2` about 10, past the
/// sampled loop's bound (`2 kv dt + kp dt^2 < 2`; its damping, derived from `k` when the spec
/// gives none, grows with it). `vjoint check` names it in the margins and warns (the spec stays
/// valid: exit 0); the controllers that ignore the virtual joints still hold.
#[test]
fn check_warns_about_a_default_that_breaks_its_bound() {
    let spec = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("generated/robots/puma560.toml"),
    )
    .unwrap();
    let light = spec.replacen("stiffness = 10000.0", "stiffness = 10000000.0", 1);
    assert_ne!(light, spec);
    let f = scratch("stiff_v4.toml", &light);
    let o = vjoint(&["check", f.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    let osc = margins_line(&out, "virtual-osc");
    assert!(osc.contains("UNSTABLE"), "{osc}");
    assert!(osc.contains("unstable at the 1 ms control period"), "{osc}");
    assert!(osc.contains("> 1 (") || osc.contains("> 2 ("), "{osc}");
    assert!(margins_line(&out, "plain-osc").contains(" hold; "), "{out}");
    let err = text(&o.stderr);
    let warning = err
        .lines()
        .find(|l| l.contains("warning: controllers: virtual-osc's default"))
        .unwrap_or_else(|| panic!("no warning:\n{err}"));
    assert!(warning.starts_with(f.to_str().unwrap()), "{warning}");
    assert!(
        warning.contains("default damping of v4 is unstable")
            || warning.contains("default stiffness of v4 is unstable"),
        "{warning}"
    );
    assert!(
        warning.ends_with("or raise its inertia, in the spec"),
        "{warning}"
    );
}

/// `vjoint simulate` on a scenario whose override breaks a bound: `kv = 3000` at 1 kHz is
/// `kv dt = 3` against 1. One line, the file, the field, the bound; exit 2; nothing run.
#[test]
fn simulate_refuses_an_unstable_override() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(root.join("experiments/scenarios/ur5e_wrist.toml")).unwrap();
    let spec = root.join("generated/robots/ur5e.toml");
    let text_of = |kv: f64| {
        format!(
            "{}\n[[controllers]]\nname = \"virtual-osc\"\nkv = {kv:?}\n",
            src.replace("../../generated/robots/ur5e.toml", spec.to_str().unwrap())
        )
    };
    let f = scratch("unstable_kv.toml", &text_of(3000.0));
    let o = vjoint(&["simulate", f.to_str().unwrap(), "--plant", "ideal"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.starts_with(f.to_str().unwrap()), "{err}");
    assert!(err.contains("controllers[0].kv"), "{err}");
    assert!(
        err.contains("unstable at the 1 ms control period: kv dt = 3.000 > 1"),
        "{err}"
    );
    assert!(text(&o.stdout).is_empty(), "{}", text(&o.stdout));
}
