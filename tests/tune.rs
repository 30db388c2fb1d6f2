//! `qdsega tune` (spec/tune.md): determinism, resume after kill -9, shards, every trial on
//! record, verify, refusals and the help, on the `toy` family.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use qdsega_harness::registry::find_tune;
use qdsega_harness::tune::{TuneOptions, TuneOutcome, TuneVerified};
use qdsega_runset::{Rerun, VerifyOptions};

/// 20 trials in batches of 5, rungs 2, 4 and 8 seeds keeping a half; five parameters of
/// every kind. `{base}` is the base config.
fn space(base: &str) -> String {
    format!(
        r##"(
    objective: "near",
    base: r#"{base}"#,
    seed: 11,
    trials: 20,
    batch: 5,
    random_trials: 5,
    rungs: [2, 4, 8],
    keep: (1, 2),
    seeds: (first: 100, count: 8),
    parameters: [
        (name: "point.x", kind: Float(low: -3.0, high: 3.0), why: "the optimum is at 1"),
        (name: "point.y", kind: Float(low: -4.0, high: 2.0), why: "the optimum is at -2"),
        (name: "steps", kind: Int(low: 0, high: 20), why: "an integer"),
        (name: "rate", kind: LogFloat(low: 1e-4, high: 1.0), why: "a log scale"),
        (name: "shape", kind: Categorical(["Bowl", "Ridge(width: 1.0)", "Ridge(width: 3.0)"]), why: "a variant"),
    ],
)"##
    )
}

const BASE: &str = "(noise: 0.5, near: 3.0)";

/// Writes the space `text` into `root/space.ron`; its path.
fn space_file(root: &Path, text: &str) -> PathBuf {
    std::fs::create_dir_all(root).unwrap();
    let p = root.join("space.ron");
    std::fs::write(&p, text).unwrap();
    p
}

fn options(space: &Path, out: &Path) -> TuneOptions {
    TuneOptions {
        out: out.to_path_buf(),
        space: space.to_path_buf(),
        resume: false,
        shard: None,
        quiet: true,
        allow_long: false,
    }
}

fn tune(opts: &TuneOptions) -> TuneOutcome {
    find_tune("toy").unwrap().tune(opts).unwrap()
}

fn tune_dir(out: &Path) -> PathBuf {
    out.join("toy/tune")
}

/// Every file under `dir` but the manifests (they record times and hosts), in path order.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(String, Vec<u8>)>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else if p.file_name().is_some_and(|n| n != "run.ron" && n != "space.ron") {
                let name = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                out.push((name, std::fs::read(&p).unwrap()));
            }
        }
    }
    let mut v = Vec::new();
    walk(dir, dir, &mut v);
    v.sort();
    v
}

fn assert_same(a: &Path, b: &Path) {
    let (fa, fb) = (files(a), files(b));
    let names = |f: &[(String, Vec<u8>)]| f.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&fa), names(&fb), "different files");
    for ((name, x), (_, y)) in fa.iter().zip(&fb) {
        assert!(x == y, "{name} differs");
    }
}

fn qdsega(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_qdsega")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The rows of a CSV file, each as (column → value).
fn rows(path: &Path) -> Vec<BTreeMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            header
                .iter()
                .cloned()
                .zip(rec.unwrap().iter().map(String::from))
                .collect()
        })
        .collect()
}

#[test]
fn the_same_space_gives_the_same_bytes_serial_and_parallel() {
    // TUNE.R7: the same space, seed and budget give byte-identical trials.csv and batches,
    // on one thread and on two.
    let root = tempfile::tempdir().unwrap();
    let sp = space_file(root.path(), &space(BASE));
    let on = |threads: usize, out: &str| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| tune(&options(&sp, &root.path().join(out))))
    };
    let a = on(1, "a");
    assert!(matches!(a, TuneOutcome::Finished { trials: 20, .. }), "{a:?}");
    on(2, "b");
    on(1, "c");
    assert_same(&tune_dir(&root.path().join("a")), &tune_dir(&root.path().join("b")));
    assert_same(&tune_dir(&root.path().join("a")), &tune_dir(&root.path().join("c")));
    // Run again into a finished tune: nothing runs, the bytes stay.
    let again = tune(&options(&sp, &root.path().join("a")));
    assert!(matches!(again, TuneOutcome::Finished { ran: 0, .. }), "{again:?}");
    assert_same(&tune_dir(&root.path().join("a")), &tune_dir(&root.path().join("c")));
    // Another sampler seed gives other trials.
    let other = space(BASE).replace("seed: 11", "seed: 12");
    let sp2 = space_file(&root.path().join("s2"), &other);
    tune(&options(&sp2, &root.path().join("d")));
    let t = |out: &str| std::fs::read(tune_dir(&root.path().join(out)).join("trials.csv")).unwrap();
    assert_ne!(t("a"), t("d"));
}

#[test]
fn every_trial_that_ran_is_in_trials_csv_and_no_run_runs_twice() {
    // TUNE.R5: every (trial, seed) run of every batch is in exactly one batch; each trial's
    // rows in trials.csv cover exactly its runs (rung r: the first rungs[r] seeds, the lower
    // rungs' runs reused); a promoted trial has its next rung's row; the budget is asked.
    let root = tempfile::tempdir().unwrap();
    let sp = space_file(root.path(), &space(BASE));
    tune(&options(&sp, root.path()));
    let dir = tune_dir(root.path());
    let mut ran: BTreeMap<(usize, u64), String> = BTreeMap::new();
    let mut batches: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    batches.sort();
    assert!(batches.len() >= 4, "{batches:?}");
    for b in &batches {
        for r in rows(&b.join("runs.csv")) {
            let key = (r["trial"].parse().unwrap(), r["seed"].parse().unwrap());
            let name = b.file_name().unwrap().to_string_lossy().into_owned();
            assert!(ran.insert(key, name).is_none(), "run {key:?} ran twice");
        }
    }
    let trials = rows(&dir.join("trials.csv"));
    let mut top: BTreeMap<usize, (usize, usize)> = BTreeMap::new(); // trial → (rung, runs)
    for (i, t) in trials.iter().enumerate() {
        let (id, rung, runs): (usize, usize, usize) = (
            t["trial"].parse().unwrap(),
            t["rung"].parse().unwrap(),
            t["runs"].parse().unwrap(),
        );
        assert_eq!(runs, [2, 4, 8][rung]);
        assert_eq!(t["seeds"], format!("100-{}", 99 + runs));
        let promoted = t["promoted"] == "true";
        let next = trials.get(i + 1).filter(|n| n["trial"] == t["trial"]);
        assert_eq!(promoted, next.is_some(), "trial {id} rung {rung}");
        if let Some(n) = next {
            assert_eq!(n["rung"], (rung + 1).to_string());
        }
        let near: usize = t["near"].parse().unwrap();
        assert_eq!(t["objective"], (near as f64 / runs as f64).to_string());
        top.insert(id, (rung, runs));
    }
    assert_eq!(top.keys().copied().collect::<Vec<_>>(), (0..20).collect::<Vec<_>>());
    for (id, (_, runs)) in &top {
        let mine: Vec<u64> = ran.keys().filter(|k| k.0 == *id).map(|k| k.1).collect();
        assert_eq!(mine, (100..100 + *runs as u64).collect::<Vec<_>>(), "trial {id}");
    }
    assert_eq!(ran.len(), top.values().map(|v| v.1).sum::<usize>());
    // Halving kept some: a trial reached the top rung, and not every trial did.
    assert!(top.values().any(|v| v.0 == 2) && top.values().any(|v| v.0 == 0));
}

#[test]
fn a_tune_killed_mid_batch_resumes_to_the_same_bytes() {
    // TUNE.R7: the command killed (SIGKILL) while its second batch is part-way, run again
    // with --resume, writes exactly what an uninterrupted tune writes.
    let root = tempfile::tempdir().unwrap();
    let sp = space_file(root.path(), &space("(noise: 0.5, near: 3.0, pause_ms: 30)"));
    let whole = root.path().join("whole");
    let part = root.path().join("part");
    tune(&options(&sp, &whole));
    let mut child = Command::new(env!("CARGO_BIN_EXE_qdsega"))
        .args(["tune", "toy", "-q", "--jobs", "1", "--space"])
        .arg(&sp)
        .arg("--out")
        .arg(&part)
        .spawn()
        .unwrap();
    let runs = tune_dir(&part).join("batch-001/work/runs");
    let t = std::time::Instant::now();
    let started = || std::fs::read_dir(&runs).is_ok_and(|mut d| d.next().is_some());
    while !started() && t.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    let _ = child.wait();
    assert!(started(), "killed before the second batch began");
    assert!(
        !tune_dir(&part).join("batch-001/run.ron").exists(),
        "the batch finished before it was killed"
    );
    let (code, _, err) = qdsega(&[
        "tune",
        "toy",
        "-q",
        "--resume",
        "--space",
        sp.to_str().unwrap(),
        "--out",
        part.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_same(&tune_dir(&whole), &tune_dir(&part));
}

#[test]
fn a_batch_in_shards_merges_and_the_tune_continues() {
    // TUNE.R6: every batch run as two shards (each shard reading the batches merged before
    // it), merged with `qdsega merge`, gives exactly the files of an unsharded tune; a batch
    // merged already is not merged again; a shard of a finished tune is refused.
    let root = tempfile::tempdir().unwrap();
    let sp = space_file(root.path(), &space(BASE));
    let whole = root.path().join("whole");
    tune(&options(&sp, &whole));
    let out = root.path().join("sharded");
    let dir = tune_dir(&out);
    let mut merged = 0;
    loop {
        let mut last = None;
        for k in 1..=2 {
            let mut o = options(&sp, &out);
            o.shard = Some((k, 2));
            match find_tune("toy").unwrap().tune(&o) {
                Ok(TuneOutcome::Shard { merge, .. }) => last = Some(merge),
                Ok(other) => panic!("{other:?}"),
                Err(e) => {
                    assert!(e.to_string().contains("no batch left"), "{e}");
                }
            }
        }
        let Some(merge) = last else { break };
        assert!(merge.starts_with("qdsega merge --out"), "{merge}");
        let shards = [dir.join("shards/1-of-2"), dir.join("shards/2-of-2")];
        let lines = qdsega_harness::cli::merge(&dir, &shards).unwrap();
        assert_eq!(lines.len(), 1, "only the new batch is merged: {lines:?}");
        assert!(lines[0].contains("merged 2 shards of batch-"), "{lines:?}");
        // Merging the same shards again leaves the batch as it is.
        let bdir = dir.join(qdsega_harness::tune::batch::name(merged));
        let before = std::fs::read(bdir.join("run.ron")).unwrap();
        let again = qdsega_harness::cli::merge(&dir, &shards).unwrap();
        assert!(again[0].contains("merged already"), "{again:?}");
        assert_eq!(std::fs::read(bdir.join("run.ron")).unwrap(), before);
        merged += 1;
    }
    assert!(merged >= 4);
    // The shards write no trials.csv; tuning on (nothing left to run) writes it and removes
    // the merged shards.
    assert!(!dir.join("trials.csv").exists());
    assert!(matches!(
        tune(&options(&sp, &out)),
        TuneOutcome::Finished { ran: 0, .. }
    ));
    assert!(!dir.join("shards").exists(), "merged shards are removed");
    assert_same(&tune_dir(&whole), &dir);
}

#[test]
fn verify_replans_every_batch_and_rederives_trials_csv() {
    // TUNE.R8: `verify` passes a finished tune (also rerunning runs), with or without --only
    // on a tune's root, and catches an edited trials.csv, an edited runs.csv, a missing
    // batch; the command exits 3 on broken results.
    let root = tempfile::tempdir().unwrap();
    let sp = space_file(root.path(), &space(BASE));
    tune(&options(&sp, root.path()));
    let entry = find_tune("toy").unwrap();
    let opts = VerifyOptions {
        rerun: Rerun { count: 2, seed: 1 },
        // Results of a test build; a dirty working tree's are refused otherwise (VER.R9).
        allow_dirty: true,
    };
    match entry.verify(root.path(), &opts) {
        TuneVerified::Ok { batches, trials, reran } => {
            assert!(batches >= 4 && trials == 20 && reran.len() >= 2 * batches, "{reran:?}");
        }
        other => panic!("{other:?}"),
    }
    let (code, _, err) = qdsega(&[
        "verify",
        root.path().to_str().unwrap(),
        "--only",
        "toy",
        "--allow-dirty",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("toy tune:") && err.contains("trials.csv re-derived"),
        "{err}"
    );
    // A tune's root needs no --only: the reproductions' absence there is no error.
    let (code, _, err) = qdsega(&["verify", root.path().to_str().unwrap(), "--allow-dirty"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("holds tunes and no reproduction's results"), "{err}");

    let dir = tune_dir(root.path());
    let broken = |why: &str| match entry.verify(
        root.path(),
        &VerifyOptions {
            allow_dirty: true,
            ..VerifyOptions::default()
        },
    ) {
        TuneVerified::Broken(w) => assert!(w.contains(why), "{w}"),
        other => panic!("tampered results verified: {other:?}"),
    };
    let trials = std::fs::read_to_string(dir.join("trials.csv")).unwrap();
    std::fs::write(dir.join("trials.csv"), trials.replacen(",false\n", ",true\n", 1)).unwrap();
    broken("does not follow from the batches");
    let (code, _, _) = qdsega(&["verify", root.path().to_str().unwrap(), "--only", "toy"]);
    assert_eq!(code, 3);
    std::fs::write(dir.join("trials.csv"), &trials).unwrap();
    let runs = dir.join("batch-001/runs.csv");
    let text = std::fs::read_to_string(&runs).unwrap();
    std::fs::write(&runs, text.replacen(",0,", ",1,", 1)).unwrap();
    broken("changed after the run");
    std::fs::write(&runs, &text).unwrap();
    std::fs::remove_file(dir.join("batch-002/run.ron")).unwrap();
    broken("incomplete tune");
}

#[test]
fn a_directory_of_another_space_is_refused() {
    // TUNE.R7: batches planned from another space (or build) are never continued.
    let root = tempfile::tempdir().unwrap();
    let sp = space_file(root.path(), &space(BASE));
    tune(&options(&sp, root.path()));
    let sp2 = space_file(
        &root.path().join("s2"),
        &space(BASE).replace("trials: 20", "trials: 21"),
    );
    let e = find_tune("toy")
        .unwrap()
        .tune(&options(&sp2, root.path()))
        .unwrap_err()
        .to_string();
    assert!(e.contains("planned from another space"), "{e}");
}

#[test]
fn bad_spaces_are_refused_naming_file_line_and_field() {
    // TUNE.R1: a base that does not parse, a base out of range, seeds outside the
    // development seeds, rungs past the seeds, a bad fraction, a parameter naming no field,
    // a parameter whose extreme value (or one of whose choices) is invalid, two parameters
    // of one field or of a field and one inside it, an unknown objective: each refused
    // before anything runs, naming the file, the line and the field.
    let root = tempfile::tempdir().unwrap();
    let good = space(BASE);
    let cases: [(&str, String, &[&str]); 11] = [
        (
            "base-syntax",
            good.replace(BASE, "(noise: 0.5,, near: 3.0)"),
            &["space.ron:3:", "base"],
        ),
        (
            "base-range",
            good.replace(BASE, "(noise: -1.0)"),
            &["space.ron:3:", "base.noise"],
        ),
        (
            "held-out",
            good.replace("first: 100, count: 8", "first: 995, count: 8"),
            &["space.ron:10:", "seeds", "development seeds 100..1000"],
        ),
        (
            "rungs",
            good.replace("[2, 4, 8]", "[2, 4, 9]"),
            &["space.ron:8:", "rungs"],
        ),
        (
            "no-field",
            good.replace("\"steps\"", "\"stepz\""),
            &["space.ron:14:", "parameters[2].name", "stepz"],
        ),
        (
            "bad-extreme",
            good.replace("LogFloat(low: 1e-4", "Float(low: -1.0"),
            &["space.ron:15:", "parameters[3].kind", "rate"],
        ),
        (
            "objective",
            good.replace("\"near\"", "\"far\""),
            &["space.ron:2:", "objective"],
        ),
        (
            "keep",
            good.replace("keep: (1, 2)", "keep: (2, 2)"),
            &["space.ron:9:", "keep"],
        ),
        (
            "bad-choice",
            good.replace("Ridge(width: 3.0)", "Ridge(width: 30.0)"),
            &["space.ron:16:", "parameters[4].kind", "shape.width"],
        ),
        (
            "twice",
            good.replace("\"point.y\"", "\"point.x\""),
            &["space.ron:13:", "parameters[1].name", "point.x"],
        ),
        (
            "nested",
            good.replace("\"point.y\"", "\"point\""),
            &["space.ron:13:", "parameters[1].name", "point.x"],
        ),
    ];
    for (what, text, needles) in &cases {
        let sp = space_file(&root.path().join(what), text);
        let out = root.path().join(what).join("out");
        let (code, _, err) = qdsega(&[
            "tune",
            "toy",
            "--space",
            sp.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 1, "{what}: {err}");
        for n in *needles {
            assert!(err.contains(n), "{what}: `{n}` not in: {err}");
        }
        assert!(!out.join("toy").exists(), "{what}: something was written");
    }
}

#[test]
fn tune_help_documents_the_command() {
    // TUNE.R9: `qdsega tune --help` says what NAME and the space file are, the output
    // layout, shards and resume, and lists the families.
    let (code, out, _) = qdsega(&["tune", "--help"]);
    assert_eq!(code, 0);
    for n in [
        "NAME is the family",
        "--space <FILE>",
        "random_trials",
        "rungs",
        "keep",
        "development seeds",
        "OUT/NAME/tune/batch-NNN/",
        "trials.csv",
        "--shard",
        "qdsega merge",
        "--resume",
        "toy",
    ] {
        assert!(out.contains(n), "`{n}` not in --help:\n{out}");
    }
}

#[test]
fn the_handstand_is_nameable_and_refuses_an_objective_it_does_not_have() {
    // TUNE.R10: `qdsega tune handstand` names the family, and a space naming an objective
    // other than its registered F7 is refused before anything runs (no trial touches a
    // handstand seed), the message listing F7.
    let root = tempfile::tempdir().unwrap();
    let text = space("()")
        .replace("point.x", "qdsega.ga.population")
        .replace("Float(low: -3.0, high: 3.0)", "Int(low: 20, high: 200)");
    let sp = space_file(root.path(), &text);
    let out = root.path().join("out");
    let (code, _, err) = qdsega(&[
        "tune",
        "handstand",
        "-q",
        "--space",
        sp.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("space.ron:2:") && err.contains("objective") && err.contains("handstand: F7"),
        "{err}"
    );
    assert!(!out.join("handstand").exists(), "something was written");
    assert!(find_tune("handstand").is_some());
}

#[test]
fn the_registered_f7_space_is_valid_and_varies_what_the_paper_leaves_open() {
    // TUNE.R12: reproductions/study/tune/f7.ron (spec/study.md, *Round 3*) loads against the
    // handstand family, and f7g.ron (*Round 3b*) is the same but for its objective F7g and
    // its sampler's seed: objective F7, the registered budget, rungs, fraction and seeds, and
    // none of what the paper states (the arm, its levels, the torque limit's pose) among
    // its parameters.
    use qdsega_harness::tune::handstand::HandstandFamily;
    use qdsega_harness::tune::space::SearchSpace;
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("reproductions/study/tune");
    let space = SearchSpace::load::<HandstandFamily>(&dir.join("f7.ron")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(space.objective, "F7");
    // TUNE.R14: round 3b's space is f7.ron's but for its objective and the sampler's seed.
    let graded = SearchSpace::load::<HandstandFamily>(&dir.join("f7g.ron")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((graded.objective.as_str(), graded.seed), ("F7g", 4));
    assert_eq!(
        SearchSpace {
            objective: space.objective.clone(),
            seed: space.seed,
            ..graded.clone()
        },
        space
    );
    assert!(space.trials >= 300);
    assert_eq!(space.rungs, [10, 20, 40]);
    assert_eq!(space.keep, (1, 3));
    assert_eq!(space.random_trials * 10, space.trials);
    assert_eq!((space.seeds.first, space.seeds.count), (100, 40));
    for p in &space.parameters {
        assert!(
            !["arm", "reference", "task", "max_step_deg"]
                .iter()
                .any(|fixed| p.name.starts_with(fixed)),
            "{} is not open",
            p.name
        );
    }
}
