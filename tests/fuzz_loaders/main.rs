//! A deterministic mutation fuzzer for the file loaders: the OBJ + MTL loader
//! (`scene::obj::load_obj`), the scene description loader (`scene::file::load_scene`) and the
//! glTF 2.0 loader (`Scene::from_gltf`).
//!
//! cargo-fuzz needs a nightly toolchain and a fuzzing crate, neither of which the project
//! has, so this is a plain integration test: a seeded PRNG mutates a corpus of valid inputs
//! (byte flips, insertions, deletions, truncation, duplicated and swapped lines, numbers
//! replaced by extreme values, face indices pushed out of range, NUL bytes, invalid UTF-8,
//! splices of two inputs, ...), every mutant is written to a file under
//! `CARGO_TARGET_TMPDIR` and loaded, and the loader must
//!
//! * not panic (each load runs under `catch_unwind`),
//! * not hang (each load runs on a worker thread and must finish within [`TIME_LIMIT`]),
//! * on `Ok`, return something renderable: every OBJ mesh passes `Mesh::validate`, every scene
//!   passes `Scene::validate`,
//! * on `Err`, return an `Error::Load` with a non-empty message that names the file.
//!
//! A failing input is saved under `target/tmp/fuzz_loaders/failures/` together with a report
//! (the panic message and backtrace) and printed as a Rust byte-string literal, ready to be
//! pasted into a regression test beside its loader (see [`scene`]).  Each input is written to disk *before* it is loaded,
//! so if the process dies outright (a stack overflow or an out-of-memory abort cannot be
//! caught) the culprit is still in `target/tmp/fuzz_loaders/<loader>-<pid>/`.
//!
//! ```text
//! cargo test --test fuzz_loaders -- --nocapture 2>&1 | grep fuzz:
//! FIATLUX_FUZZ_ITERATIONS=200000 FIATLUX_FUZZ_SEED=7 cargo test --release --test fuzz_loaders -- --nocapture
//! ```
//!
//! `FIATLUX_FUZZ_ITERATIONS` sets the number of mutants per loader (default
//! [`DEFAULT_ITERATIONS`], sized so the file runs in a few seconds on two cores),
//! `FIATLUX_FUZZ_SEED` the seed (default fixed, so every run tests the same inputs and a
//! failure reproduces).  `FIATLUX_FUZZ_NO_SKIP=1` also loads the slow scene inputs that the
//! default run skips (see [`scene::known_scene_failure`]).
//!
//! One module per loader, with its corpus and its contract ([`obj`] for OBJ + MTL, [`scene`]
//! for scene files, [`gltf`] for glTF), one for the [`mutate`]ions and one for the [`worker`] thread that runs the
//! loads; the fuzz loop and the harness's self check are here.

#[path = "../common/mod.rs"]
mod common;

mod gltf;
mod mutate;
mod obj;
mod scene;
mod worker;

use fiatlux::scene::file::load_scene;
use fiatlux::scene::obj::{load_obj, load_obj_with, LoadOptions};
use fiatlux::scene::procedural::SplitMix64;
use fiatlux::Error;
use mutate::{mutant, mutate_face_index, number_spans, string_spans};
use scene::{known_scene_failure, FOUND_PLANE_SEGMENTS, SCENES};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use worker::{Job, Verdict, Worker};

/// Mutants per loader in a default run.  About 1 ms per load in the dev profile (the scene
/// corpus generates spheres and tori of a few thousand triangles), so both loaders together
/// take a few seconds, well under the 20 s this file may take on a two-core machine.
const DEFAULT_ITERATIONS: usize = 5000;

/// The default seed: fixed, so that `cargo test` is reproducible.
const DEFAULT_SEED: u64 = 0x0F1A_7105_F022_0001;

/// A load slower than this counts as a hang.  Every corpus input loads in milliseconds, so a
/// mutant that takes seconds has found a path whose cost the input controls.
const TIME_LIMIT: Duration = Duration::from_secs(2);

/// Mutants are cut to this size: growth by repeated duplication would otherwise only make the
/// run slower, and the loaders' interesting paths are all reachable with small files.
const MAX_INPUT: usize = 64 * 1024;

/// Failures saved and printed in full per run; the rest are only counted.
const MAX_REPORTED: usize = 8;

/// One fuzz input: the files written into the input's folder, the first being the one that is
/// loaded (the others are the MTL or OBJ files it refers to, mutated now and then as well).
#[derive(Clone, Debug)]
struct Case {
    files: Vec<(&'static str, Vec<u8>)>,
}

/// Which loader a case is for: the mutations pick their dictionaries by it.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Kind {
    Obj,
    Scene,
    Gltf,
}

impl Kind {
    /// The loader's name in reports and folder names.
    fn name(self) -> &'static str {
        match self {
            Kind::Obj => "obj",
            Kind::Scene => "scene",
            Kind::Gltf => "gltf",
        }
    }
}

// ------------------------------------------------------------------------------------------
// The loaders' contracts: what both promise about an error
// ------------------------------------------------------------------------------------------

/// Checks an error: `Error::Load` (both loaders report nothing else), a message that says
/// something, and a displayed form that names the file.  `path_ok` decides whether the file
/// the error is about is acceptable.
fn check_error(error: &Error, path_ok: impl Fn(&Path) -> bool) -> Verdict {
    let shown = error.to_string();
    match error {
        Error::Load { path, message } => {
            if message.trim().is_empty() {
                Verdict::Violation(format!("error with an empty message: {shown:?}"))
            } else if !path_ok(path) {
                Verdict::Violation(format!(
                    "error about an unexpected file {}: {shown}",
                    path.display()
                ))
            } else if !shown.contains(&path.display().to_string()) {
                Verdict::Violation(format!("error does not name the file: {shown}"))
            } else {
                Verdict::Refused
            }
        }
        other => Verdict::Violation(format!("not an Error::Load: {other:?}")),
    }
}

// ------------------------------------------------------------------------------------------
// The fuzz loop
// ------------------------------------------------------------------------------------------

fn env_number(name: &str) -> Option<u64> {
    let value = std::env::var(name).ok()?;
    let value = value.trim();
    let parsed = match value.strip_prefix("0x") {
        Some(hex) => u64::from_str_radix(hex, 16),
        None => value.parse(),
    };
    Some(parsed.unwrap_or_else(|_| panic!("{name}={value:?} is not a number")))
}

fn tmp_root() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz_loaders")
}

/// `data` as a Rust byte-string literal, for pasting a failing input into a regression test.
/// Lines end in `\n\` + line break to keep the literal readable; since such a continuation
/// also swallows the next line's leading blanks, a space that starts a line is escaped.
fn byte_literal(data: &[u8]) -> String {
    let mut s = String::from("b\"");
    let mut line_start = false;
    for &b in data {
        match b {
            b'\n' => s.push_str("\\n\\\n"),
            b'\r' => s.push_str("\\r"),
            b'\t' => s.push_str("\\t"),
            b'"' => s.push_str("\\\""),
            b'\\' => s.push_str("\\\\"),
            b' ' if line_start => s.push_str("\\x20"),
            0x20..=0x7e => s.push(b as char),
            _ => {
                let _ = write!(s, "\\x{b:02x}");
            }
        }
        line_start = b == b'\n';
    }
    s.push('"');
    s
}

/// Writes the files of `case` into `dir`; returns the path of the one to load.
fn write_case(dir: &Path, case: &Case) -> PathBuf {
    std::fs::create_dir_all(dir).expect("create the fuzz input folder");
    for (name, data) in &case.files {
        std::fs::write(dir.join(name), data).expect("write a fuzz input");
    }
    dir.join(case.files[0].0)
}

/// Saves a failing input with its report and returns a description for the test's failure
/// message.
fn save_failure(loader: &str, label: &str, case: &Case, what: &str) -> String {
    let dir = tmp_root()
        .join("failures")
        .join(format!("{loader}-{label}"));
    let _ = std::fs::remove_dir_all(&dir);
    write_case(&dir, case);
    let mut report = format!("{loader} {label}: {what}\n");
    for (name, data) in &case.files {
        let _ = writeln!(report, "\n{name} = {}", byte_literal(data));
    }
    let _ = std::fs::write(dir.join("report.txt"), &report);
    format!("{report}\n(saved in {})", dir.display())
}

/// Statistics of one fuzz run.
#[derive(Default)]
struct Stats {
    inputs: usize,
    ok: usize,
    errors: usize,
    panics: usize,
    violations: usize,
    skipped: usize,
    caught_inside: usize,
    slowest: Duration,
    failures: Vec<String>,
}

/// Loads one case on `worker` and checks the result: `label` names it in reports.  A load
/// that does not return within the time limit ends the process (see the comment inside).
fn run_case(
    worker: &Worker,
    kind: Kind,
    dir: &Path,
    case: &Case,
    options: Option<LoadOptions>,
    label: &str,
    stats: &mut Stats,
) {
    let loader = kind.name();
    let path = write_case(dir, case);
    let text = case.files[0].1.clone();
    let job: Job = match kind {
        Kind::Obj => Box::new(move || {
            let result = match options {
                None => load_obj(&path),
                Some(options) => load_obj_with(&path, &options),
            };
            obj::check(&path, result)
        }),
        Kind::Scene => Box::new(move || scene::check(&path, &text, load_scene(&path))),
        Kind::Gltf => Box::new(move || gltf::check(&path)),
    };
    let want_backtrace = stats.failures.len() < MAX_REPORTED;
    stats.inputs += 1;
    let Some(outcome) = worker.run(job, want_backtrace) else {
        // The load is still running and cannot be stopped from here; it may be allocating
        // without bound (that is how the known scene failure behaves), so rather than let the
        // other tests run beside it until the machine runs out of memory, report and end the
        // whole test process now.
        let report = save_failure(
            loader,
            label,
            case,
            &format!("HANG: the load did not finish within {TIME_LIMIT:?} (options {options:?})"),
        );
        common::say(&format!("fuzz: {loader}: {report}"));
        // The input is saved with the failure; the working copy is not needed any more.
        let _ = std::fs::remove_dir_all(dir);
        common::say("fuzz: ending the test process: a load that hangs cannot be stopped");
        std::process::exit(101);
    };
    stats.slowest = stats.slowest.max(outcome.elapsed);
    stats.caught_inside += outcome.caught_inside;
    let failure = match outcome.verdict {
        Ok(Verdict::Loaded) => {
            stats.ok += 1;
            None
        }
        Ok(Verdict::Refused) => {
            stats.errors += 1;
            None
        }
        Ok(Verdict::Violation(v)) => {
            stats.violations += 1;
            Some(format!("VIOLATION: {v}"))
        }
        Err(panic) => {
            stats.panics += 1;
            Some(format!("PANIC: {panic}"))
        }
    };
    let failure = failure
        .or_else(|| (outcome.elapsed > TIME_LIMIT).then(|| format!("SLOW: {:?}", outcome.elapsed)));
    if let Some(what) = failure {
        if stats.failures.len() < MAX_REPORTED {
            let what = format!("{what}\n(options {options:?})");
            stats
                .failures
                .push(save_failure(loader, label, case, &what));
        } else {
            stats.failures.push(String::new());
        }
    }
}

/// Fuzzes one loader: the corpus first (each input must load), then the mutants.
fn fuzz(kind: Kind) {
    let (loader, corpus) = match kind {
        Kind::Obj => ("obj", obj::corpus()),
        Kind::Scene => ("scene", scene::corpus()),
        Kind::Gltf => ("gltf", gltf::corpus()),
    };
    let iterations =
        env_number("FIATLUX_FUZZ_ITERATIONS").map_or(DEFAULT_ITERATIONS, |n| n as usize);
    let seed = env_number("FIATLUX_FUZZ_SEED").unwrap_or(DEFAULT_SEED);
    let no_skip = std::env::var_os("FIATLUX_FUZZ_NO_SKIP").is_some_and(|v| v != "0");
    // Each loader its own stream, so that changing one corpus does not change the other's
    // inputs.
    let mut rng = SplitMix64::new(seed ^ (kind as u64 + 1).wrapping_mul(0xA076_1D64_78BD_642F));
    let dir = tmp_root().join(format!("{loader}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let worker = Worker::new(loader);
    let started = Instant::now();

    // A corpus input that does not load would make its mutants test only the error path.
    let mut corpus_stats = Stats::default();
    for (i, case) in corpus.iter().enumerate() {
        run_case(
            &worker,
            kind,
            &dir,
            case,
            None,
            &format!("corpus-{i}"),
            &mut corpus_stats,
        );
        assert!(
            corpus_stats.ok == i + 1,
            "{loader} corpus input {i} does not load cleanly:\n{}",
            corpus_stats.failures.join("\n")
        );
    }

    // Mutants that still load are mutated further: errors stop a loader early, so stacking
    // mutations on accepted inputs reaches the later stages (normals, materials, validation).
    let mut pool: Vec<Case> = corpus.clone();
    let mut stats = Stats::default();
    for i in 0..iterations {
        let base = if pool.len() > corpus.len() && rng.below(100) < 30 {
            rng.pick(&pool[corpus.len()..]).clone()
        } else {
            rng.pick(&corpus).clone()
        };
        let other = rng.pick(&pool).clone();
        let case = mutant(&base, &other, kind, &mut rng);
        let options = match kind {
            Kind::Obj => obj::options(&mut rng),
            Kind::Scene | Kind::Gltf => None,
        };
        if kind == Kind::Scene && !no_skip && known_scene_failure(&case.files[0].1) {
            stats.inputs += 1;
            stats.skipped += 1;
            continue;
        }
        let label = format!("seed{seed:x}-{i}");
        let ok_before = stats.ok;
        run_case(&worker, kind, &dir, &case, options, &label, &mut stats);
        if stats.ok > ok_before {
            if pool.len() < corpus.len() + 64 {
                pool.push(case);
            } else {
                let k = corpus.len() + rng.below(64);
                pool[k] = case;
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);

    let mut line = format!(
        "fuzz: {loader}: {} inputs, ok {}, errors {}, {} panics, slowest {} ms",
        stats.inputs,
        stats.ok,
        stats.errors,
        stats.panics,
        stats.slowest.as_millis()
    );
    if stats.violations > 0 {
        let _ = write!(line, ", {} contract violations", stats.violations);
    }
    if kind == Kind::Scene {
        let _ = write!(line, ", {} skipped as the known failure", stats.skipped);
    }
    if stats.caught_inside > 0 {
        let _ = write!(
            line,
            ", {} parser panics caught by the loader",
            stats.caught_inside
        );
    }
    let _ = write!(
        line,
        " (seed {seed:#x}, {:.1} s)",
        started.elapsed().as_secs_f64()
    );
    common::say(&line);

    let reported: Vec<&String> = stats.failures.iter().filter(|f| !f.is_empty()).collect();
    assert!(
        stats.failures.is_empty(),
        "{loader}: {} failing inputs, the first {}:\n\n{}",
        stats.failures.len(),
        reported.len(),
        reported
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n\n")
    );
}

// ------------------------------------------------------------------------------------------
// Regression cases (the cases themselves are beside their loader)
// ------------------------------------------------------------------------------------------

/// Loads one fixed input through the fuzz harness and fails on anything the fuzzer would
/// report.
fn regression(kind: Kind, label: &str, files: Vec<(&'static str, Vec<u8>)>) {
    let loader = kind.name();
    let dir = tmp_root().join(format!("{loader}-{label}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let worker = Worker::new(label);
    let mut stats = Stats::default();
    run_case(
        &worker,
        kind,
        &dir,
        &Case { files },
        None,
        label,
        &mut stats,
    );
    let _ = std::fs::remove_dir_all(&dir);
    assert!(stats.failures.is_empty(), "{}", stats.failures.join("\n\n"));
}

// ------------------------------------------------------------------------------------------
// The harness's self check
// ------------------------------------------------------------------------------------------

/// The checks themselves: the mutations, the estimate of the known failure and the contract
/// checks must work, or a clean fuzz run means nothing.
#[test]
fn harness_self_check() {
    let mut rng = SplitMix64::new(1);
    let corpus = obj::corpus();
    let mut changed = 0;
    for _ in 0..200 {
        let case = mutant(&corpus[1], &corpus[2], Kind::Obj, &mut rng);
        changed += usize::from(case.files[0].1 != corpus[1].files[0].1);
    }
    assert!(changed > 150, "only {changed} of 200 mutants differ");

    let mut data = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec();
    while !mutate_face_index(&mut data, &mut rng) {}
    assert_ne!(&data[..], b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_eq!(number_spans(b"v 1 -2.5e3 m2.mtl").len(), 2);
    assert_eq!(string_spans(br#"{"a": "b\"c"}"#), vec![(2, 3), (7, 11)]);

    assert!(!known_scene_failure(SCENES[0].as_bytes()));
    let big = r#"{ "objects": [ { "mesh": { "plane": { "width": 1, "depth": 1, "segments": 4294967295 } } } ] }"#;
    assert!(known_scene_failure(big.as_bytes()));
    let ico = "// comment\n{ \"objects\": [ { \"mesh\": { \"icosphere\": { \"radius\": 1, \"subdivisions\": 9 } } } ] }";
    assert!(known_scene_failure(ico.as_bytes()));

    // A missing file is an error naming it; a panic inside a job is caught and reported.
    let missing = tmp_root().join("no-such-file.obj");
    assert!(matches!(
        obj::check(&missing, load_obj(&missing)),
        Verdict::Refused
    ));
    let worker = Worker::new("self-check");
    let outcome = worker
        .run(Box::new(|| panic!("deliberate")), true)
        .expect("finishes");
    assert!(outcome
        .verdict
        .as_ref()
        .is_err_and(|e| e.contains("deliberate")));
    assert!(byte_literal(b"a\"\\\n\xff").starts_with("b\"a\\\"\\\\\\n"));

    // The regression input is the corpus scene with exactly the two edits the fuzzer made
    // (which also checks that `byte_literal`'s line continuations kept every blank).
    let edited = SCENES[0]
        .replace(r#""intensity": [1, 1, 1]"#, r#""intensity": [1, 90, 1]"#)
        .replace(r#""segments": 3 }"#, r#""segments": 2147483648 }"#);
    assert_eq!(std::str::from_utf8(FOUND_PLANE_SEGMENTS).unwrap(), edited);
    assert!(known_scene_failure(FOUND_PLANE_SEGMENTS));
}
