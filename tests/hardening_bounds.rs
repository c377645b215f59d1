//! Hostile inputs, third round (issue 23): every input channel's bounds, through the release
//! binary. Each row of the table is one clear line naming the file, exit 2, within a
//! second; the big inputs are generated here into the test's temporary directory.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// Each refusal must come this fast (the bounds are checked before any heavy work).
const WITHIN: Duration = Duration::from_secs(1);

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("hardening_bounds");
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn write(name: &str, text: &str) -> PathBuf {
    let path = dir().join(name);
    std::fs::write(&path, text).expect("write input");
    path
}

/// Run `vjoint ARGS`; returns (exit code, stderr, elapsed).
fn vjoint(args: &[&str]) -> (Option<i32>, String, Duration) {
    let start = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run vjoint");
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        start.elapsed(),
    )
}

/// Exit 2, exactly one line on stderr starting with `file` and holding every fragment, in
/// less than [`WITHIN`].
fn refused(args: &[&str], file: &Path, fragments: &[&str]) -> String {
    let (code, err, elapsed) = vjoint(args);
    assert_eq!(code, Some(2), "{args:?}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: not one line: {err:?}"
    );
    let line = err.trim_end().to_string();
    assert!(
        line.starts_with(&file.display().to_string()),
        "{args:?}: does not name the file: {line}"
    );
    for f in fragments {
        assert!(line.contains(f), "{args:?}: {f:?} missing in: {line}");
    }
    assert!(elapsed < WITHIN, "{args:?}: took {elapsed:?}: {line}");
    line
}

/// `n` elements `<x>` nested inside `<robot>`, after one link (the 350 kB and 1.2 MB
/// files for n = 50 000 and 200 000).
fn nested_urdf(n: usize) -> String {
    format!(
        "<robot name=\"deep\">\n<link name=\"a\"/>\n{}{}\n</robot>\n",
        "<x>".repeat(n),
        "</x>".repeat(n)
    )
}

/// A valid serial chain of `n` revolute joints, each link with a mass.
fn chain_urdf(n: usize) -> String {
    let mut s = String::from("<robot name=\"chain\">\n<link name=\"l0\"/>\n");
    for i in 1..=n {
        s += &format!(
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\n\
             <joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"0 0 0.1\"/><axis xyz=\"0 {} {}\"/><limit lower=\"-2\" upper=\"2\" velocity=\"3\" effort=\"40\"/></joint>\n",
            i - 1,
            i % 2,
            1 - i % 2
        );
    }
    s + "</robot>\n"
}

/// The spec `vjoint import` wrote for [`chain_urdf`]`(n)` (before the bound), with `virtuals`
/// prismatic virtual joints on the base.
fn chain_spec(n: usize, virtuals: usize) -> String {
    let mut s = String::from("name = \"chain\"\nplacement = \"urdf\"\n");
    for i in 1..=n {
        s += &format!(
            "\n[[joints]]\nname = \"j{i}\"\nkind = \"revolute\"\norigin = {{ xyz = [0.0, 0.0, 0.1], rpy = [0.0, 0.0, 0.0] }}\n\
             axis = [0.0, {}.0, {}.0]\nlimits = {{ position = [-2.0, 2.0], velocity = 3.0, effort = 40.0 }}\n\
             [joints.link]\nmass = 1.0\ncom = [0.0, 0.0, 0.0]\ninertia = {{ xx = 0.01, yy = 0.01, zz = 0.01, xy = 0.0, xz = 0.0, yz = 0.0 }}\n",
            i % 2,
            1 - i % 2
        );
    }
    for k in 1..=virtuals {
        let axis = ["[1.0, 0.0, 0.0]", "[0.0, 1.0, 0.0]", "[0.0, 0.0, 1.0]"][k % 3];
        s += &format!(
            "\n[[virtual_joints]]\nname = \"v{k}\"\nkind = \"prismatic\"\nafter = \"base\"\naxis = {axis}\ninertia = 50.0\nstiffness = 500000.0\n"
        );
    }
    s + &format!("\n[control_point]\nframe = \"j{n}\"\n")
}

/// 1-based line of the first line of `text` starting with `prefix`, counting `nth` matches.
fn line_of(text: &str, prefix: &str, nth: usize) -> usize {
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.starts_with(prefix))
        .nth(nth)
        .map(|(i, _)| i + 1)
        .expect("the line is there")
}

#[test]
fn deeply_nested_urdf_is_refused_before_parsing() {
    let bound = vjoint_urdf::MAX_URDF_DEPTH;
    // The rows: 50 000 nested elements aborted with a stack overflow, 200 000 ran past
    // 60 s. The element passing the bound is `<x>` number MAX - 1 (`<robot>` is depth 1), on
    // line 3 where all of them sit.
    for n in [50_000, 200_000] {
        let file = write(&format!("nested_{n}.urdf"), &nested_urdf(n));
        let line = refused(
            &["import", file.to_str().unwrap()],
            &file,
            &["urdf:3: error: <x>:", &format!("at most {bound}")],
        );
        assert!(
            line.contains(&format!("nested {} elements deep", bound + 1)),
            "{line}"
        );
    }
    // Nested exactly to the bound (`<robot>` plus MAX - 1 levels of `<x>`): imported (no
    // joints, a link only, which the importer accepts), so the bound is where it says.
    let file = write("nested_ok.urdf", &nested_urdf(bound - 1));
    let (code, err, _) = vjoint(&["import", file.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn huge_urdf_is_refused_before_parsing() {
    let max = vjoint_urdf::MAX_URDF_ELEMENTS;
    let flat = format!(
        "<robot name=\"flat\">\n<link name=\"a\"/>\n{}</robot>\n",
        "<x/>\n".repeat(max)
    );
    let file = write("flat.urdf", &flat);
    // `<robot>` and `<link>` are elements 1 and 2, so the `<x/>` on line max + 1 is number
    // max + 1.
    refused(
        &["import", file.to_str().unwrap()],
        &file,
        &[&format!(
            "urdf:{}: error: <x>: more than {max} elements",
            max + 1
        )],
    );
    let padding = "<!-- padding -->\n".repeat(vjoint_urdf::MAX_URDF_BYTES / 17 + 1);
    let big = format!("<robot name=\"big\">\n<link name=\"a\"/>\n{padding}</robot>\n");
    let file = write("big.urdf", &big);
    refused(
        &["import", file.to_str().unwrap()],
        &file,
        &["urdf: error: file size:", "8 MiB"],
    );
}

#[test]
fn long_chains_are_refused_by_every_command() {
    let max = vjoint_model::MAX_JOINTS;
    // The 20 000-joint URDF (6 MB): refused before parsing by its element count.
    let file = write("chain_20000.urdf", &chain_urdf(20_000));
    refused(
        &["import", file.to_str().unwrap()],
        &file,
        &["more than 100000 elements"],
    );
    // A 1000-joint chain passes the XML bounds; the import stops at joint max + 1.
    let text = chain_urdf(1000);
    let file = write("chain_1000.urdf", &text);
    let joint = format!("<joint name=\"j{}\"", max + 1);
    let line = text.lines().position(|l| l.contains(&joint)).unwrap() + 1;
    refused(
        &["import", file.to_str().unwrap()],
        &file,
        &[
            &format!("urdf:{line}: error: joint \"j{}\"", max + 1),
            &format!("movable joint {} of 1000", max + 1),
            &format!("at most {max} joints"),
            "--base/--tip",
        ],
    );
    // The spec the import used to write for 20 000 joints (6 MB): refused unread by its size.
    let file = write("chain_20000.toml", &chain_spec(20_000, 0));
    for cmd in ["check", "suggest", "generate"] {
        refused(
            &[cmd, file.to_str().unwrap()],
            &file,
            &["larger than 1 MiB", "at most 32 joints"],
        );
    }
    // Under the size bound: the joint count, at the first joint over it.
    let text = chain_spec(max + 1, 0);
    let file = write("chain_33.toml", &text);
    let at = line_of(&text, "[[joints]]", max);
    for cmd in ["check", "suggest", "generate"] {
        refused(
            &[cmd, file.to_str().unwrap()],
            &file,
            &[&format!(
                "toml:{at}: error: joints: {} joints: a spec has at most {max}",
                max + 1
            )],
        );
    }
    // Real and virtual joints together.
    let text = chain_spec(max - 2, 3);
    let file = write("chain_30_3.toml", &text);
    let at = line_of(&text, "[[virtual_joints]]", 2);
    refused(
        &["check", file.to_str().unwrap()],
        &file,
        &[&format!(
            "toml:{at}: error: virtual_joints: {} real and 3 virtual joints",
            max - 2
        )],
    );
    // Exactly at the bound: accepted (eval: the cheapest command that loads the model).
    let file = write("chain_32.toml", &chain_spec(max, 0));
    let q = vec!["0"; max].join(",");
    let (code, err, _) = vjoint(&["eval", file.to_str().unwrap(), "--q", &q]);
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn unbounded_spec_reads_are_refused() {
    // A FIFO-like endless file: the read stops at the bound instead of filling the memory.
    let zero = Path::new("/dev/zero");
    if zero.exists() {
        refused(&["check", "/dev/zero"], zero, &["larger than 1 MiB"]);
    }
}

/// A scenario on the PUMA (the wrist scenario's start) with `path` as its segments and
/// `settle`, written to `name`.
fn puma_scenario(name: &str, settle: &str, path: &str) -> PathBuf {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("generated/robots/puma560.toml");
    let text = format!(
        "spec = {:?}\nsettle = {settle}\n[start]\nq = [0.0, -0.3, 0.5, 0.0, 0.07, 0.0]\n{path}",
        spec.display().to_string()
    );
    write(name, &text)
}

fn line(offset: &str, duration: &str) -> String {
    format!("[[path]]\nkind = \"line\"\noffset = {offset}\nduration = {duration}\n")
}

#[test]
fn simulated_time_is_bounded_before_any_allocation() {
    let max = vjoint::experiments::scenario_file::MAX_SIMULATED_TIME;
    // The rows: these aborted on allocating the records up front (exit 134).
    let file = puma_scenario("long_path.toml", "0.5", &line("[0.0, 0.0, 0.1]", "1e12"));
    refused(
        &["simulate", file.to_str().unwrap(), "--plant", "ideal"],
        &file,
        &[
            "path[0].duration: 1000000000000 s",
            &format!("at most {max} s"),
        ],
    );
    let file = puma_scenario("long_settle.toml", "1e9", &line("[0.0, 0.0, 0.1]", "3.0"));
    refused(
        &["simulate", file.to_str().unwrap(), "--plant", "ideal"],
        &file,
        &["settle: 1000000000 s", &format!("at most {max} s")],
    );
    // Each part under the bound, the sum over it.
    let segments = line("[0.0, 0.0, 0.05]", "40.0") + &line("[0.0, 0.0, -0.05]", "40.0");
    let file = puma_scenario("long_sum.toml", "0.5", &segments);
    refused(
        &["simulate", file.to_str().unwrap()],
        &file,
        &["path: the segments and settle last 80.5 s in all"],
    );
}

#[test]
fn a_path_out_of_reach_is_the_files_error() {
    // The row: a 50 m offset was accepted and "diverged" at 0.36 s.
    let file = puma_scenario("far.toml", "0.5", &line("[50.0, 0.0, 0.0]", "3.0"));
    let msg = refused(
        &["simulate", file.to_str().unwrap(), "--plant", "ideal"],
        &file,
        &[
            "path[0]: the pose at",
            "is out of reach",
            " from the nearest pose the arm reaches",
        ],
    );
    let number = |after: &str, before: &str| -> f64 {
        let rest = msg.split(after).nth(1).expect(after);
        rest.split(before)
            .next()
            .unwrap()
            .trim()
            .parse()
            .expect(after)
    };
    let (pct, t, gap) = (
        number("the pose at ", " %"),
        number("(t = ", " s)"),
        number("out of reach: ", " m"),
    );
    // The arm (about 1 m of reach from the start, 0.5 m out) leaves the line early: with the
    // quintic timing s(f) ~ 10 f^3, 1 m of the 50 m is at f ~ 0.13. The continuation reached
    // the previous sample, at most 50 m / MAX_SAMPLES further back, so the nearest pose the arm
    // reaches is at most that far, and the pose named is beyond the tolerance.
    assert!(pct > 0.0 && pct < 30.0, "{msg}");
    assert!((t - 3.0 * pct / 100.0).abs() < 0.01 + 3.0 * 0.005, "{msg}");
    let spacing = 50.0 / vjoint::experiments::reach::MAX_SAMPLES as f64;
    assert!(
        gap > vjoint::experiments::reach::REACH_TOLERANCE && gap <= spacing * 1.01,
        "{msg}"
    );
    // The same line of 0.1 m loads: the bound is reach, not the offset's kind.
    let file = puma_scenario("near.toml", "0.5", &line("[0.0, 0.0, 0.1]", "3.0"));
    vjoint::experiments::scenarios::load(&file).expect("a reachable line loads");
    // Within the workspace but past a joint limit: q1 of the PUMA is limited to +-2.79 rad
    // (generated/robots/puma560.toml). The whole pose turned rigidly about the base axis by
    // 3.49 rad (an arc about z through the origin with the same turn of the orientation) is
    // q1 + 3.49 with every other joint unchanged: past the limit from q1 = 0.
    let arc = "[[path]]\nkind = \"arc\"\ncenter = [0.0, 0.0, 0.0]\naxis = [0.0, 0.0, 1.0]\nangle = 3.49\nturn = { axis = [0.0, 0.0, 1.0], angle = 3.49 }\nduration = 4.0\n";
    let file = puma_scenario("past_limit.toml", "0.5", arc);
    let msg = refused(
        &["simulate", file.to_str().unwrap(), "--plant", "ideal"],
        &file,
        &[
            "path[0]: the pose at",
            "out of reach within the joint limits (q1 at a limit)",
        ],
    );
    // Independent route: q1 = 3.49 s(f) under the quintic timing, so the limit is crossed
    // where s(f) = 2.7925 / 3.49 (bisection); the pose named is there, to the percent shown.
    let pct: f64 = msg
        .split("the pose at ")
        .nth(1)
        .unwrap()
        .split(" %")
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let s_at = |f: f64| vjoint::experiments::trajectory::quintic(f).0;
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if 3.49 * s_at(mid) < 2.7925 {
            lo = mid
        } else {
            hi = mid
        }
    }
    assert!((pct / 100.0 - lo).abs() < 0.015, "crossing at {lo}: {msg}");
}

#[test]
fn shipped_scenarios_still_load_quickly() {
    for name in vjoint::experiments::scenarios::NAMES {
        let start = Instant::now();
        vjoint::experiments::scenarios::shipped(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            start.elapsed() < Duration::from_millis(500),
            "{name}: {:?}",
            start.elapsed()
        );
    }
}
