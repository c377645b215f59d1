//! CLI error paths `tests/cli.rs` does not cover (issue 7): every one exits non-zero with a
//! clear first line; our own errors are exactly one line. Argument errors come from clap: exit
//! 2, an `error: ...` line, then clap's usage hint. `--help` of `simulate` and `demo` carries
//! an example like the other subcommands'.

mod cli_support;
use cli_support::{stderr, vjoint};

/// Exit `code`, stderr's first line contains every fragment; `one_line`: nothing else.
fn fails(args: &[&str], code: i32, fragments: &[&str], one_line: bool) {
    let o = vjoint(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
    let first = err.lines().next().unwrap_or("");
    for f in fragments {
        assert!(
            first.contains(f),
            "{args:?}: first line {first:?} lacks {f:?}"
        );
    }
    if one_line {
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{args:?}: one line: {err:?}"
        );
    }
}

#[test]
fn argument_errors_exit_2_with_a_clear_first_line() {
    fails(
        &["frobnicate"],
        2,
        &["error:", "unrecognized subcommand", "frobnicate"],
        false,
    );
    fails(&["check"], 2, &["error:", "required arguments"], false);
    fails(
        &["eval", "generated/robots/puma560.toml"],
        2,
        &["error:", "required"],
        false,
    );
    fails(&["generate"], 2, &["error:", "required"], false);
    fails(&["simulate"], 2, &["error:", "required"], false);
    fails(
        &["simulate", "wrist", "--plant", "weird"],
        2,
        &["error:", "weird"],
        false,
    );
    fails(
        &["check", "a.toml", "--frob"],
        2,
        &["error:", "--frob"],
        false,
    );
}

#[test]
fn simulate_rejects_unknown_scenarios_and_controllers_in_one_line() {
    fails(
        &["simulate", "nosuch"],
        2,
        &["unknown scenario", "nosuch", "wrist"],
        true,
    );
    fails(
        &["simulate", "wrist", "--controller", "nosuch"],
        2,
        &["unknown controller", "nosuch", "virtual-osc"],
        true,
    );
}

#[test]
fn unwritable_outputs_fail_in_one_line() {
    fails(
        &[
            "generate",
            "generated/robots/planar2.toml",
            "-o",
            "/nonexistent/dir/x.rs",
        ],
        1,
        &["/nonexistent/dir/x.rs", "cannot write"],
        true,
    );
    // /proc refuses new directories even to root.
    fails(
        &[
            "simulate",
            "planar2",
            "--controller",
            "virtual-osc",
            "--out",
            "/proc/vjoint-out",
        ],
        1,
        &["/proc/vjoint-out"],
        true,
    );
}

#[test]
fn help_of_simulate_and_demo_has_an_example() {
    for sub in ["simulate", "demo"] {
        let o = vjoint(&[sub, "--help"]);
        assert!(o.status.success(), "{sub}: {}", stderr(&o));
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            out.contains(&format!("Example: vjoint {sub}")),
            "{sub}: {out}"
        );
    }
    let o = vjoint(&["--help"]);
    let out = String::from_utf8_lossy(&o.stdout);
    for sub in ["check", "eval", "generate", "simulate", "demo"] {
        assert!(out.contains(sub), "top-level help lists {sub}: {out}");
    }
}
