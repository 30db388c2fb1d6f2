//! Run integrity, tried as a new user would, with faults and bad input (spec/config.md,
//! RUN.R*, VER.R*, BAD.R*): resume, the lock, stale files, verify's re-judging and exit
//! codes, bounds, and clear errors. Each test names the failure it guards against.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use common::{options, reproduce, verify};
use qdsega_runset::{Outcome, Verified};

const SMALL: &str = "(
    qdsega: (learning: (episodes: 10), ga: (population: 10, generations: 3)),
    seeds: (first: 1, count: 2),
    sweep: (references: [FirstKHorizontal(k: 3)], seeds: 1),
    witness: (planner: (max_expansions: 100), joints: [2], margins: [1.0]),
)";

fn qdsega(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_qdsega")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn finished(root: &Path) -> PathBuf {
    reproduce("handstand", &options(SMALL, root)).unwrap();
    root.join("handstand")
}

#[test]
fn resume_after_the_figure_run_continues_the_rest() {
    // RUN.R7 (failure 1): killed after the figure run finished, `--resume` runs the rest
    // instead of failing; a finished run leaves no checkpoint or work directory behind.
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("k");
    let mut opts = options(SMALL, &dir);
    opts.shard = Some((1, 3)); // holds run 0, the figure run
    reproduce("handstand", &opts).unwrap();
    std::fs::remove_file(dir.join("handstand/shard.ron")).unwrap();
    let mut opts = options(SMALL, &dir);
    opts.resume = true;
    assert!(matches!(reproduce("handstand", &opts).unwrap(), Outcome::Finished(_)));
    assert!(!dir.join("handstand/work").exists());
    assert!(dir.join("handstand/run.ron").exists());
}

#[test]
fn stale_temporary_files_are_removed() {
    // RUN.R8 (failure 3): temporary files of killed writers (dead pids) do not survive the
    // next run into the directory.
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("handstand");
    std::fs::create_dir_all(&dir).unwrap();
    let stale = dir.join(".generations.csv.tmp-4000000000");
    std::fs::write(&stale, "half a file").unwrap();
    finished(root.path());
    assert!(!stale.exists());
}

#[test]
fn a_second_writer_is_refused() {
    // RUN.R6 (failure 4): while one run holds the directory, another is refused with a clear
    // error (and exit code 1 from the command line).
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("handstand");
    let _held = qdsega_runset::DirLock::acquire(&dir).unwrap();
    let e = reproduce("handstand", &options(SMALL, root.path()))
        .unwrap_err()
        .to_string();
    assert!(e.contains("being written by another run"), "{e}");
}

#[test]
fn a_fresh_run_never_mixes_with_an_old_one() {
    // RUN.R9 (failure 4): a rerun without --resume first removes the old outputs and the
    // manifest, so a directory either holds one complete run or says it is incomplete.
    let root = tempfile::tempdir().unwrap();
    let dir = finished(root.path());
    let mut opts = options(SMALL, root.path());
    opts.shard = Some((1, 2)); // an interrupted rerun: half the runs, no writers
    reproduce("handstand", &opts).unwrap();
    assert!(!dir.join("run.ron").exists() && !dir.join("claims.csv").exists());
    match verify("handstand", root.path()) {
        Verified::Broken(why) => assert!(why.contains("incomplete"), "{why}"),
        Verified::Claims(_) => panic!("an interrupted run verified"),
    }
}

fn rewrite(path: &Path, f: impl Fn(String) -> String) {
    let text = std::fs::read_to_string(path).unwrap();
    std::fs::write(path, f(text)).unwrap();
}

/// Rewrites the manifest's hash of `file` to match its current bytes (a careful forger).
fn rehash(dir: &Path, file: &str) {
    let bytes = std::fs::read(dir.join(file)).unwrap();
    let new = qdsega_runset::sha256_hex(&bytes);
    let mut m: qdsega_runset::Manifest = ron::from_str(&std::fs::read_to_string(dir.join("run.ron")).unwrap()).unwrap();
    for f in &mut m.files {
        if f.0 == file {
            f.1 = new.clone();
        }
    }
    std::fs::write(dir.join("run.ron"), ron::to_string(&m).unwrap()).unwrap();
}

/// An edit of a file's text.
type Edit = Box<dyn Fn(String) -> String>;

#[test]
fn verify_rejudges_instead_of_trusting_claims_csv() {
    // VER.R1 (failure 5): a `fail` edited to `pass`, a failing row deleted, or a made-up row
    // is caught — by the file hashes, and, where the manifest was forged too, by re-judging
    // every claim from the records.
    let root = tempfile::tempdir().unwrap();
    let dir = finished(root.path());
    let original = std::fs::read_to_string(dir.join("claims.csv")).unwrap();
    assert!(original.contains(",fail"), "the small run should fail some claims");
    let broken = |why: &str| match verify("handstand", root.path()) {
        Verified::Broken(w) => assert!(w.contains(why), "{w}"),
        Verified::Claims(_) => panic!("tampered results verified"),
    };
    let edits: [(&str, Edit); 3] = [
        ("fail→pass", Box::new(|t: String| t.replace(",fail", ",pass"))),
        (
            "row deleted",
            Box::new(|t: String| {
                t.lines()
                    .filter(|l| !l.ends_with(",fail"))
                    .map(|l| format!("{l}\n"))
                    .collect()
            }),
        ),
        ("made up", Box::new(|t: String| t + "H99,Fig. 99,x,y,z,pass\n")),
    ];
    for (what, edit) in &edits {
        std::fs::write(dir.join("claims.csv"), &original).unwrap();
        rewrite(&dir.join("claims.csv"), edit);
        broken("changed after the run");
        rehash(&dir, "claims.csv");
        broken("does not follow from the records");
        let _ = what;
    }
    // Restored, it verifies again.
    std::fs::write(dir.join("claims.csv"), &original).unwrap();
    rehash(&dir, "claims.csv");
    assert!(matches!(verify("handstand", root.path()), Verified::Claims(_)));
}

/// A forger's edit of a manifest.
type ManifestEdit = Box<dyn Fn(&mut qdsega_runset::Manifest)>;

#[test]
fn verify_checks_the_manifest_against_the_run_set() {
    // VER.R3: a manifest that claims another reproduction, another number of runs, or that
    // leaves out an output the writers write (hashes of the files it lists all correct) is
    // refused.
    let root = tempfile::tempdir().unwrap();
    let dir = finished(root.path());
    let text = std::fs::read_to_string(dir.join("run.ron")).unwrap();
    let original: qdsega_runset::Manifest = ron::from_str(&text).unwrap();
    let edits: [(&str, ManifestEdit); 3] = [
        ("name", Box::new(|m| m.reproduction = "snake".into())),
        ("runs", Box::new(|m| m.runs += 1)),
        ("file left out", Box::new(|m| m.files.retain(|(f, _)| f != "sweep.svg"))),
    ];
    for (what, edit) in &edits {
        let mut m = original.clone();
        edit(&mut m);
        std::fs::write(dir.join("run.ron"), ron::to_string(&m).unwrap()).unwrap();
        match verify("handstand", root.path()) {
            Verified::Broken(w) => assert!(w.contains("does not describe"), "{what}: {w}"),
            Verified::Claims(_) => panic!("{what}: a forged manifest verified"),
        }
    }
    std::fs::write(dir.join("run.ron"), text).unwrap();
    assert!(matches!(verify("handstand", root.path()), Verified::Claims(_)));
}

const SMALL_SNAKE: &str = "(
    qdsega: (learning: (episodes: 4, max_steps: 4), ga: (population: 5, generations: 2)),
    seeds: (first: 1, count: 2),
    baseline: (amplitude: (min: 0.5, max: 0.5, points: 1), phase_offset: (min: 1.0, max: 1.0, points: 1),
               frequency: (min: 3.0, max: 3.0, points: 1)),
    baseline_duration: 2.0,
    baseline_transient: 1.0,
    round2: Some((seeds: (first: 150, count: 1), rules: [Rest])),
)";

#[test]
fn verify_rejudges_the_snake_claims() {
    // SNT.R10: an edited snake `claims.csv` is caught by its hash and, with the manifest
    // forged too, by re-judging S1–S4 from `runs.csv`, `baseline.csv` and `diagnosis.csv`;
    // an edited `runs.csv` (the figure run made penalised) is caught the same way.
    let root = tempfile::tempdir().unwrap();
    reproduce("snake", &options(SMALL_SNAKE, root.path())).unwrap();
    let dir = root.path().join("snake");
    let verdict = || verify("snake", root.path());
    let broken = |why: &str| match verdict() {
        Verified::Broken(w) => assert!(w.contains(why), "{w}"),
        Verified::Claims(_) => panic!("tampered snake results verified"),
    };
    assert!(matches!(verdict(), Verified::Claims(_)));
    let claims = std::fs::read_to_string(dir.join("claims.csv")).unwrap();
    assert!(claims.contains(",fail"), "the small run should fail some claims");
    rewrite(&dir.join("claims.csv"), |t| t.replace(",fail", ",pass"));
    broken("changed after the run");
    rehash(&dir, "claims.csv");
    broken("does not follow from the records");
    std::fs::write(dir.join("claims.csv"), &claims).unwrap();
    rehash(&dir, "claims.csv");
    assert!(matches!(verdict(), Verified::Claims(_)));
    let runs = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    let figure = runs.lines().nth(1).unwrap();
    assert!(
        figure.starts_with("0,figure,") && figure.ends_with(",false"),
        "{figure}"
    );
    let forged = runs.replacen(figure, &format!("{},true", &figure[..figure.len() - ",false".len()]), 1);
    std::fs::write(dir.join("runs.csv"), forged).unwrap();
    broken("changed after the run");
    rehash(&dir, "runs.csv");
    broken("does not follow from the records");
}

/// A REPORT.md in `dir` holding only the default claims markers around "keep me", and its text.
fn report_with_empty_claims_table(dir: &Path) -> (PathBuf, String) {
    let report = dir.join("REPORT.md");
    let text = format!(
        "# R\n{}\nkeep me\n{}\n",
        qdsega_runset::claims::BEGIN,
        qdsega_runset::claims::END
    );
    std::fs::write(&report, &text).unwrap();
    (report, text)
}

#[test]
fn verify_exit_codes_and_report_refusal() {
    // VER.R2 (failure 6): `verify EMPTYDIR --report R` exits 3 and leaves R untouched; a
    // failing claim exits 1; usage errors exit 2.
    let root = tempfile::tempdir().unwrap();
    let (report, text) = report_with_empty_claims_table(root.path());
    let empty = root.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let (code, _, err) = qdsega(&["verify", empty.to_str().unwrap(), "--report", report.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("not updated"), "{err}");
    assert_eq!(std::fs::read_to_string(&report).unwrap(), text);
    let (code, _, _) = qdsega(&["verify", "--no-such-flag"]);
    assert_eq!(code, 2);
    let (code, _, err) = qdsega(&["reproduce", "handstnad"]);
    assert_eq!(code, 2, "unknown reproduction: {err}");
}

#[test]
fn report_with_only_refuses_to_drop_the_other_reproductions_claims() {
    // VER.R14: `verify DIR --only handstand --report R`, where DIR also holds the snake's
    // claims, would write a table without them: it exits 2 naming the snake and leaves R as
    // it was.
    let root = tempfile::tempdir().unwrap();
    let (report, text) = report_with_empty_claims_table(root.path());
    let dir = root.path().join("results");
    for n in ["handstand", "snake"] {
        std::fs::create_dir_all(dir.join(n)).unwrap();
        std::fs::write(
            dir.join(n).join("claims.csv"),
            "id,source,paper,measured,tolerance,verdict\n",
        )
        .unwrap();
    }
    let (code, _, err) = qdsega(&[
        "verify",
        dir.to_str().unwrap(),
        "--only",
        "handstand",
        "--report",
        report.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--only leaves out snake") && err.contains("--only snake"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&report).unwrap(), text);
}

#[test]
fn empty_or_impossible_work_is_refused() {
    // BAD.R1 (failure 7): a seed range that overflows and a zero torque limit are config
    // errors naming the field, not runs of nothing.
    let root = tempfile::tempdir().unwrap();
    let cases = [
        ("(seeds: (first: 18446744073709551615, count: 2))", "seeds.first"),
        ("(seeds: (first: 1, count: 0))", "seeds.count"),
        ("(reference: Limit(0.0))", "reference"),
        (
            "(reference: Angles([-90.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]))",
            "reference",
        ),
    ];
    for (i, (text, field)) in cases.iter().enumerate() {
        let opts = options(text, &root.path().join(format!("c{i}")));
        let e = reproduce("handstand", &opts).unwrap_err().to_string();
        assert!(e.contains(field) && e.contains("small.ron"), "{text}: {e}");
        assert!(!root.path().join(format!("c{i}/handstand/claims.csv")).exists());
    }
}

#[test]
fn work_that_cannot_fit_is_refused_before_it_starts() {
    // BAD.R2 (failure 8): a population of 10^11 is refused with a memory estimate (no
    // abort, no output); a run of days is estimated (plan cost).
    let root = tempfile::tempdir().unwrap();
    let opts = options("(qdsega: (ga: (population: 100000000000)))", root.path());
    let e = reproduce("handstand", &opts).unwrap_err().to_string();
    assert!(e.contains("cannot fit") && e.contains("GiB"), "{e}");
    assert!(!root.path().join("handstand/claims.csv").exists());
    let cfg: qdsega_harness::reproductions::handstand::HandstandConfig =
        qdsega_runset::config::parse("x", "(qdsega: (ga: (generations: 1000000000000)))").unwrap();
    assert!(cfg.setup().cost().seconds > 86_400.0);
}

#[test]
fn errors_come_early_and_in_plain_words() {
    // BAD.R3 (failure 9): `--out` naming a file fails before any computing; an overflowing
    // seed range says so; a fraction where a whole number belongs says so; an option a
    // reproduction has no use for is refused.
    let root = tempfile::tempdir().unwrap();
    let file = root.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let t = std::time::Instant::now();
    let (code, _, err) = qdsega(&["reproduce", "reachable", "--out", file.to_str().unwrap(), "-q"]);
    assert_eq!(code, 1);
    assert!(err.contains("not a directory"), "{err}");
    assert!(t.elapsed().as_secs_f64() < 5.0, "the error came late");
    // reachable has no figure seed: `--seed` is refused, not silently ignored.
    let out = root.path().join("r");
    let (code, _, err) = qdsega(&[
        "reproduce",
        "reachable",
        "--seed",
        "3",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("--seed does not apply"), "{err}");
    assert!(!out.join("reachable/run.ron").exists());
    let e = qdsega_runset::config::parse_seed_range("1..=18446744073709551615").unwrap_err();
    assert!(e.contains("largest seed"), "{e}");
    let e = qdsega_runset::config::parse_seed_range("1..99999999999999999999").unwrap_err();
    assert!(e.contains("larger than the largest seed"), "{e}");
    let e = qdsega_runset::config::parse::<qdsega_harness::reproductions::handstand::HandstandConfig>(
        "f.ron",
        "(qdsega: (ga: (population: 2.5)))",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("whole number") && e.contains("2.5") && e.contains("f.ron:1:"),
        "{e}"
    );
}

#[test]
fn a_partial_config_keeps_the_preset_everywhere() {
    // CFG.R10 (failure 10): giving only `qdsega.ga.generations` keeps the rest of the
    // reproduction's preset (population, mutation, …), for every reproduction.
    let root = tempfile::tempdir().unwrap();
    let p = root.path().join("partial.ron");
    std::fs::write(&p, "(qdsega: (ga: (generations: 5)))").unwrap();
    use qdsega_runset::config::{load_onto, parse};
    let snake_preset: qdsega_harness::reproductions::snake::SnakeConfig =
        parse("s", qdsega_harness::reproductions::snake::DEFAULT_CONFIG).unwrap();
    let snake: qdsega_harness::reproductions::snake::SnakeConfig =
        load_onto(&p, qdsega_harness::reproductions::snake::DEFAULT_CONFIG).unwrap();
    let mut expected = snake_preset.clone();
    expected.setup.qdsega.ga.generations = 5;
    assert_eq!(snake, expected);
    let hs_preset: qdsega_harness::reproductions::handstand::HandstandConfig =
        parse("h", qdsega_harness::reproductions::handstand::DEFAULT_CONFIG).unwrap();
    let hs: qdsega_harness::reproductions::handstand::HandstandConfig =
        load_onto(&p, qdsega_harness::reproductions::handstand::DEFAULT_CONFIG).unwrap();
    assert_eq!(hs.qdsega.ga.population, hs_preset.qdsega.ga.population);
    assert_eq!(hs.qdsega.ga.immigrants, hs_preset.qdsega.ga.immigrants);
    assert_eq!(hs.qdsega.ga.generations, 5);
    let re_preset: qdsega_harness::reproductions::reachable::ReachableConfig =
        parse("r", qdsega_harness::reproductions::reachable::DEFAULT_CONFIG).unwrap();
    let re: qdsega_harness::reproductions::reachable::ReachableConfig =
        load_onto(&p, qdsega_harness::reproductions::reachable::DEFAULT_CONFIG).unwrap();
    assert_eq!(re.qdsega.ga.initial, re_preset.qdsega.ga.initial);
    assert_eq!(re.qdsega.ga.generations, 5);
}

#[test]
fn reproduce_all_prints_a_summary() {
    // RUN.R10 (failure 11): the summary of several reproductions lists each one's time and
    // claims and the total; uninformative claims are counted apart, never as passing.
    use qdsega_harness::cli::ReproductionStatus::Done;
    let lines = qdsega_harness::cli::summary_lines(
        &[
            (
                "handstand",
                Done {
                    pass: 6,
                    fail: 6,
                    uninformative: 0,
                    seconds: 12.0,
                },
            ),
            (
                "reachable",
                Done {
                    pass: 6,
                    fail: 1,
                    uninformative: 2,
                    seconds: 3.5,
                },
            ),
        ],
        15.5,
    );
    assert_eq!(lines.len(), 4);
    assert!(
        lines[1].contains("handstand") && lines[1].ends_with("6 pass, 6 fail"),
        "{lines:?}"
    );
    assert!(lines[2].ends_with("6 pass, 1 fail, 2 uninformative"), "{lines:?}");
    assert!(
        lines[3].contains("total") && lines[3].ends_with("12 pass, 7 fail, 2 uninformative"),
        "{lines:?}"
    );
}

#[test]
fn the_slurm_script_maps_array_tasks_onto_shards() {
    // RUN.R12: scripts/slurm-shards.sbatch parses, and array task K of N runs
    // `qdsega reproduce NAME --shard K/N --out shards/NAME/K` (checked with a stand-in
    // `qdsega` that prints its arguments); an array that does not start at 1 is refused.
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/slurm-shards.sbatch");
    let ok = Command::new("bash").arg("-n").arg(&script).status().unwrap();
    assert!(ok.success(), "the script does not parse");
    let bin = tempfile::tempdir().unwrap();
    let fake = bin.path().join("qdsega");
    std::fs::write(&fake, "#!/usr/bin/env bash\necho \"$@\"\n").unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!("{}:{}", bin.path().display(), std::env::var("PATH").unwrap_or_default());
    let run = |k: &str, n: &str, min: &str| {
        Command::new("bash")
            .arg(&script)
            .arg("study")
            .env("PATH", &path)
            .env("SLURM_ARRAY_TASK_ID", k)
            .env("SLURM_ARRAY_TASK_COUNT", n)
            .env("SLURM_ARRAY_TASK_MIN", min)
            .env("SLURM_CPUS_PER_TASK", "2")
            .output()
            .unwrap()
    };
    for k in 1..=8 {
        let out = run(&k.to_string(), "8", "1");
        assert!(out.status.success());
        assert_eq!(
            String::from_utf8_lossy(&out.stdout).trim(),
            format!("reproduce study --shard {k}/8 --out shards/study/{k} --jobs 2 --quiet")
        );
        // The shard argument the script builds is one the command line accepts.
        assert_eq!(qdsega_runset::parse_shard(&format!("{k}/8")), Ok((k, 8)));
    }
    assert!(!run("1", "8", "0").status.success());
}

// ---- Run integrity, round 2 (issue 20) ----

/// The manifest of `dir`.
fn manifest(dir: &Path) -> qdsega_runset::Manifest {
    ron::from_str(&std::fs::read_to_string(dir.join("run.ron")).unwrap()).unwrap()
}

fn git(dir: &Path, args: &[&str]) -> String {
    let out = Command::new("git").arg("-C").arg(dir).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "git {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).trim().to_owned()
}

#[test]
fn the_manifest_names_the_build_not_the_directory() {
    // RUN.R14 (issue 20, item 1): the manifest records the commit and dirty flag the binary
    // was built from (embedded by build.rs), and the host and crate version, whether the
    // run starts inside another git repository or outside any.
    let root = tempfile::tempdir().unwrap();
    let other = root.path().join("other-repo");
    std::fs::create_dir_all(&other).unwrap();
    git(&other, &["init", "-q"]);
    git(
        &other,
        &[
            "-c",
            "user.name=t",
            "-c",
            "user.email=t@t",
            "commit",
            "-q",
            "--allow-empty",
            "-m",
            "x",
        ],
    );
    let other_head = git(&other, &["rev-parse", "HEAD"]);
    let cfg = root.path().join("small.ron");
    std::fs::write(&cfg, SMALL).unwrap();
    let outside = root.path().join("outside");
    std::fs::create_dir_all(&outside).unwrap();
    for cwd in [&other, &outside] {
        let out = Command::new(env!("CARGO_BIN_EXE_qdsega"))
            .current_dir(cwd)
            .env("GIT_CEILING_DIRECTORIES", root.path())
            .args(["reproduce", "handstand", "-q", "--config"])
            .arg(&cfg)
            .arg("--out")
            .arg(cwd.join("out"))
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let m = manifest(&cwd.join("out/handstand"));
        assert_eq!(m.commit.as_deref(), qdsega_runset::build_commit(), "{cwd:?}");
        assert_ne!(m.commit.as_deref(), Some(other_head.as_str()));
        assert_eq!(m.dirty, qdsega_runset::build_dirty());
        assert_eq!(m.host, qdsega_runset::host_name());
        assert!(!m.host.is_empty());
        assert_eq!(m.version, env!("CARGO_PKG_VERSION"));
    }
    // Built in this checkout, the commit is its HEAD (unless built from a source archive).
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    if let Ok(o) = Command::new("git")
        .arg("-C")
        .arg(here)
        .args(["rev-parse", "HEAD"])
        .output()
    {
        if o.status.success() {
            let head = String::from_utf8_lossy(&o.stdout).trim().to_owned();
            assert_eq!(qdsega_runset::build_commit(), Some(head.as_str()));
        }
    }
    let (code, stdout, _) = qdsega(&["--version"]);
    assert_eq!(code, 0);
    assert!(stdout.contains(qdsega_runset::build_description()), "{stdout}");
}

/// `verify --rerun` of reproduction `name` under `root`.
fn verify_rerun(name: &str, root: &Path, count: usize) -> (Verified, Vec<String>) {
    let opts = qdsega_runset::VerifyOptions {
        rerun: qdsega_runset::Rerun { count, seed: 7 },
        allow_dirty: true,
    };
    let v = qdsega_harness::registry::find(name).unwrap().verify_with(root, &opts);
    (v.verified, v.reran)
}

#[test]
fn verify_rederives_figure_data_and_reruns_runs() {
    // VER.R4 (issue 20, item 2): every table and figure is re-derived from the records file
    // and compared byte for byte, so one value changed in generations.csv (Fig. 7's data),
    // seeds.csv, sweep.csv, fig7.svg or behaviour.ron, its hash recomputed in run.ron, is
    // caught, naming the file and its first differing line; `--rerun` re-executes runs
    // (the figure run always) and compares their records.
    let root = tempfile::tempdir().unwrap();
    let dir = finished(root.path());
    let (v, reran) = verify_rerun("handstand", root.path(), 3);
    assert!(matches!(v, Verified::Claims(_)), "{v:?}");
    assert_eq!(reran.len(), 3, "{reran:?}");
    assert!(reran[0].starts_with("run 0 (figure"), "{reran:?}");
    let tamperings: [(&str, &str, &str); 5] = [
        ("generations.csv", "\n3,", "\n3,1"),
        ("seeds.csv", ",true", ",false"),
        ("sweep.csv", "\n", "\n9"),
        ("fig7.svg", "<polyline", "<polyline stroke-width=\"9\""),
        ("behaviour.ron", "(", "( "),
    ];
    for (file, from, to) in tamperings {
        let original = std::fs::read_to_string(dir.join(file)).unwrap();
        let text_before = std::fs::read_to_string(dir.join("run.ron")).unwrap();
        let tampered = original.replacen(from, to, 1);
        assert!(tampered != original, "{file}: the tampering changed nothing");
        std::fs::write(dir.join(file), &tampered).unwrap();
        rehash(&dir, file);
        match verify_rerun("handstand", root.path(), 3).0 {
            Verified::Broken(w) => {
                assert!(
                    w.contains(file) && w.contains("line ") && w.contains("re-deriving"),
                    "{file}: {w}"
                )
            }
            Verified::Claims(_) => panic!("{file}: tampered figure data verified"),
        }
        std::fs::write(dir.join(file), original).unwrap();
        std::fs::write(dir.join("run.ron"), text_before).unwrap();
    }
    assert!(matches!(verify("handstand", root.path()), Verified::Claims(_)));
}

#[test]
fn verify_rerun_catches_forged_records() {
    // VER.R5 (issue 20, item 2): records forged before the writers ran (every output and
    // hash consistent with them) pass the re-derivation but not `--rerun`, which re-executes
    // the figure run and names the records file, its line and the run.
    let root = tempfile::tempdir().unwrap();
    let mut opts = options(SMALL, &root.path().join("shard"));
    opts.shard = Some((1, 1));
    reproduce("handstand", &opts).unwrap();
    let sdir = root.path().join("shard/handstand");
    let rec = sdir.join("work/runs/00000.ron");
    let text = std::fs::read_to_string(&rec).unwrap();
    let forged = text.replacen("goal_episodes: 0", "goal_episodes: 3", 1);
    assert_ne!(forged, text);
    std::fs::write(&rec, &forged).unwrap();
    let sm_path = sdir.join("shard.ron");
    let mut sm: qdsega_runset::ShardManifest = ron::from_str(&std::fs::read_to_string(&sm_path).unwrap()).unwrap();
    sm.records[0].1 = qdsega_runset::sha256_hex(forged.as_bytes());
    std::fs::write(&sm_path, ron::to_string(&sm).unwrap()).unwrap();
    let merged = root.path().join("merged");
    qdsega_harness::cli::merge(&merged, &[root.path().join("shard")]).unwrap();
    assert!(matches!(verify("handstand", &merged), Verified::Claims(_)));
    match verify_rerun("handstand", &merged, 1).0 {
        Verified::Broken(w) => assert!(
            w.contains("records.txt.gz: line 2") && w.contains("rerunning run 0"),
            "{w}"
        ),
        Verified::Claims(_) => panic!("forged records survived a rerun of the figure run"),
    }
}

#[test]
fn verify_exits_3_on_tampered_figure_data_and_checks_one_reproduction_alone() {
    // VER.R6 (issue 20, items 2 and 7): from the command line, `verify --rerun 3` exits 3
    // on tampered figure data, naming the file; `--only handstand` checks a directory that
    // holds only the handstand without failing for the others' absence.
    let root = tempfile::tempdir().unwrap();
    let dir = finished(root.path());
    let r = root.path().to_str().unwrap();
    let (code, _, err) = qdsega(&["verify", r, "--only", "handstand", "--rerun", "3", "--allow-dirty"]);
    assert!(code == 0 || code == 1, "{code}: {err}");
    assert!(err.contains("reran run 0"), "{err}");
    let (code, _, _) = qdsega(&["verify", r]);
    assert_eq!(code, 3, "the others are missing");
    rewrite(&dir.join("generations.csv"), |t| t.replacen("\n3,", "\n3,1", 1));
    rehash(&dir, "generations.csv");
    let (code, _, err) = qdsega(&["verify", r, "--only", "handstand", "--rerun", "3", "--allow-dirty"]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("generations.csv: line "), "{err}");
}

#[test]
fn jobs_are_bounded_by_the_cores() {
    // CLI.R2 (issue 20, item 3): `--jobs` beyond 4 × the cores is a usage error (exit 2)
    // naming --jobs-max, before anything runs or is created; --jobs-max lowers the bound.
    assert!(qdsega_harness::cli::check_jobs(8, None, 2).is_ok());
    assert!(qdsega_harness::cli::check_jobs(9, None, 2)
        .unwrap_err()
        .contains("--jobs-max"));
    assert!(qdsega_harness::cli::check_jobs(9, Some(16), 2).is_ok());
    assert!(qdsega_harness::cli::check_jobs(3, Some(2), 64).is_err());
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let (code, _, err) = qdsega(&[
        "reproduce",
        "handstand",
        "--jobs",
        "99999999999",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--jobs 99999999999") && err.contains("--jobs-max"),
        "{err}"
    );
    assert!(!out.exists(), "a refused run created {out:?}");
}

#[test]
fn long_work_is_refused_unless_allowed_and_leaves_nothing() {
    // BAD.R5 (issue 20, item 3): work estimated beyond 24 hours (a 1000-link snake) is
    // refused before it starts, also under -q, with its estimate and --allow-long named; a
    // refused config leaves no `<out>/<name>/` behind.
    let root = tempfile::tempdir().unwrap();
    let opts = options("(robot: (n_links: 1000))", root.path());
    assert!(opts.quiet);
    let e = reproduce("snake", &opts).unwrap_err().to_string();
    assert!(e.contains("--allow-long") && e.contains("24-hour"), "{e}");
    assert!(!root.path().join("snake").exists(), "a refused run left its directory");
    // A config refused by validation leaves nothing either.
    let e = reproduce("handstand", &options("(max_step_deg: 0.0)", root.path()))
        .unwrap_err()
        .to_string();
    assert!(e.contains("max_step_deg"), "{e}");
    assert!(!root.path().join("handstand").exists());
}

#[test]
fn absurd_resolutions_and_sizes_are_refused_naming_the_field() {
    // BAD.R6 (issue 20, items 3 and 6): `max_step_deg: 1e-300` and `0.0` are refused by
    // validation naming the field, with a range in short numbers (not 330 digits); an arm
    // of absurd size (link_length 1e300) is refused naming `arm.link_length` (it panicked
    // in the run before); an empty list of study arms names `arms`, not `literal`.
    let root = tempfile::tempdir().unwrap();
    for bad in ["1e-300", "0.0"] {
        let e = reproduce("handstand", &options(&format!("(max_step_deg: {bad})"), root.path()))
            .unwrap_err()
            .to_string();
        assert!(e.contains("max_step_deg") && e.contains("0.001"), "{e}");
        assert!(e.len() < 200, "{} characters: {e}", e.len());
    }
    let e = reproduce("handstand", &options("(arm: (link_length: 1e300))", root.path()))
        .unwrap_err()
        .to_string();
    assert!(e.contains("arm.link_length") && e.contains(":1:"), "{e}");
    let e = reproduce("study", &options("(arms: [])", root.path()))
        .unwrap_err()
        .to_string();
    assert!(e.contains("field `arms`") && !e.contains("literal"), "{e}");
    let e = qdsega::config::in_closed("x", 0.0, f64::MIN_POSITIVE, 1.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("2.2250738585072014e-308") && e.len() < 100, "{e}");
}

#[test]
fn messages_are_short_plain_and_never_block() {
    // CFG.R11 (issue 20, item 6): a 5 MB bad value is not echoed whole; a byte-order mark
    // is read past; a seed range reads as seeds, not as `SeedRange { … }`; the memory
    // refusal names no field unless it found the one that drives it, and suggests --jobs K
    // only where K runs at once fit; a FIFO given as a config is refused at once instead
    // of blocking.
    let root = tempfile::tempdir().unwrap();
    let huge = format!("(literal: \"{}\")", "x".repeat(5_000_000));
    let e = reproduce("study", &options(&huge, root.path()))
        .unwrap_err()
        .to_string();
    assert!(e.contains("literal"), "{}", &e[..200.min(e.len())]);
    assert!(e.len() < 1000, "{} characters", e.len());
    let p = root.path().join("bom.ron");
    std::fs::write(&p, "\u{feff}(qdsega: (ga: (generations: 3)))").unwrap();
    let cfg: qdsega_harness::reproductions::handstand::HandstandConfig =
        qdsega_runset::config::load_onto(&p, qdsega_harness::reproductions::handstand::DEFAULT_CONFIG).unwrap();
    assert_eq!(cfg.qdsega.ga.generations, 3);
    let e = reproduce(
        "study",
        &options(
            "(dev_seeds: (first: 1, count: 5), heldout_seeds: (first: 3, count: 5))",
            root.path(),
        ),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("heldout_seeds") && !e.contains("SeedRange"), "{e}");
    assert!(e.contains("seeds 3..8"), "{e}");
    let too_big = |fits| {
        qdsega_runset::RunError::TooBig {
            need_gib: 100.0,
            have_gib: 1.0,
            threads: 2,
            fits,
            driver: None,
        }
        .to_string()
    };
    assert!(
        !too_big(1).contains("population") && too_big(1).contains("--jobs 1"),
        "{}",
        too_big(1)
    );
    assert!(!too_big(0).contains("--jobs"), "{}", too_big(0));
    let fifo = root.path().join("fifo.ron");
    let made = Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success());
    if made {
        let (tx, rx) = std::sync::mpsc::channel();
        let f = fifo.clone();
        std::thread::spawn(move || {
            let _ = tx.send(qdsega::io::read_text(&f).map(drop).map_err(|e| e.to_string()));
        });
        let r = rx.recv_timeout(std::time::Duration::from_secs(10));
        let e = r.expect("reading a FIFO blocked").unwrap_err();
        assert!(e.contains("not a regular file"), "{e}");
    }
}

#[test]
fn reproduce_all_refuses_options_up_front_and_lists_what_it_skipped() {
    // CLI.R3, RUN.R17 (issue 20, items 4 and 6): `reproduce all --seed 5` is refused before
    // anything runs (reachable takes no figure seed), leaving nothing; a reproduction skipped
    // because another run holds its directory is listed in the summary, and the exit code
    // is non-zero.
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let (code, _, err) = qdsega(&["reproduce", "all", "--seed", "5", "-q", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("reachable") && err.contains("nothing was run"), "{err}");
    assert!(!out.join("handstand").exists(), "the handstand ran before the refusal");
    // Every directory held by a live process of this host: each is skipped, and said so.
    let me = format!("{} {}\n", std::process::id(), qdsega_runset::host_name());
    for e in qdsega_harness::registry::REPRODUCTIONS {
        std::fs::create_dir_all(out.join(e.name())).unwrap();
        std::fs::write(out.join(e.name()).join(".lock"), &me).unwrap();
    }
    let (code, stdout, err) = qdsega(&["reproduce", "all", "-q", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    let n = qdsega_harness::registry::REPRODUCTIONS.len();
    assert_eq!(stdout.matches("SKIPPED").count(), n, "{stdout}");
    assert!(
        stdout.contains(&format!("{n} of {n} reproductions skipped")),
        "{stdout}"
    );
}

#[test]
fn shards_stay_apart_from_finished_results() {
    // RUN.R18 (issue 20, item 5): `--resume --shard 1/2` into finished results is refused
    // and writes no shard.ron or work/ beside them; `merge --out` into a shard directory is
    // refused (the shard keeps its manifest); a directory given to merge without a shard is
    // named.
    let root = tempfile::tempdir().unwrap();
    let dir = finished(root.path());
    let mut opts = options(SMALL, root.path());
    opts.resume = true;
    opts.shard = Some((1, 2));
    let e = reproduce("handstand", &opts).unwrap_err().to_string();
    assert!(e.contains("finished results"), "{e}");
    assert!(!dir.join("shard.ron").exists() && !dir.join("work").exists());
    assert!(matches!(verify("handstand", root.path()), Verified::Claims(_)));

    let s1 = root.path().join("s1");
    let mut opts = options(SMALL, &s1);
    opts.shard = Some((1, 1));
    reproduce("handstand", &opts).unwrap();
    let e = qdsega_harness::cli::merge(&s1, std::slice::from_ref(&s1))
        .unwrap_err()
        .to_string();
    assert!(e.contains("holds a shard"), "{e}");
    assert!(s1.join("handstand/shard.ron").exists());
    let empty = root.path().join("nothing-here");
    std::fs::create_dir_all(&empty).unwrap();
    let e = qdsega_harness::cli::merge(&root.path().join("m"), &[s1.clone(), empty.clone()])
        .unwrap_err()
        .to_string();
    assert!(e.contains(&empty.display().to_string()), "{e}");
}

/// The `y` of every `<text>` of `svg` that shows `label`.
fn text_y(svg: &str, label: &str) -> Vec<f64> {
    svg.lines()
        .filter(|l| l.starts_with("<text") && l.contains(&format!(">{label}</text>")))
        .filter_map(|l| l.split("y=\"").nth(1)?.split('"').next()?.parse().ok())
        .collect()
}

/// The top of the first clip rectangle (the plot area, with its margin) of `svg`.
fn plot_top(svg: &str) -> f64 {
    let clip = svg
        .lines()
        .find(|l| l.starts_with("<clipPath"))
        .expect("a clipped plot");
    clip.split(" y=\"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn committed_figures_keep_their_legends_off_the_data() {
    // FIG.R2 (issue 20, item 7): in the committed fig7.svg and fig7_seeds.svg the legend
    // (which covered the Q-table curve of generations 1-4) is above the plot area, and
    // reachable.svg has a legend, above its plot too.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("reproductions");
    for (file, label) in [
        ("handstand/fig7.svg", "Q-table size N_s × N_a (right axis)"),
        ("handstand/fig7_seeds.svg", "Q-table size (median) (right axis)"),
        ("reachable/reachable.svg", "SOCP bound on holdable tips"),
    ] {
        let svg = std::fs::read_to_string(root.join(file)).unwrap();
        let ys = text_y(&svg, label);
        assert!(!ys.is_empty(), "{file}: no legend entry `{label}`");
        let top = plot_top(&svg);
        assert!(
            ys.iter().all(|&y| y < top),
            "{file}: legend at y {ys:?}, the plot starts at {top}"
        );
    }
}

// ---- Forgers, provenance, leftovers and messages ----

/// `run.ron` of `dir` with every `dirty: true` made `dirty: false`: results as a clean
/// build would have written them, so that these tests do not depend on the state of the
/// checkout they are built from.
fn clean(dir: &Path) {
    rewrite(&dir.join("run.ron"), |t| t.replace("dirty: true", "dirty: false"));
}

/// The runs a verify reran, as its stderr lists them (`reran run 0 (…), run 3 (…)`).
fn reran(stderr: &str) -> String {
    stderr
        .lines()
        .find_map(|l| l.split_once("reran ").map(|(_, r)| r.to_owned()))
        .unwrap_or_default()
}

/// The seed a verify says it drew its reruns with (`--rerun-seed S`).
fn drawn_seed(stderr: &str) -> Option<u64> {
    let at = stderr.find("--rerun-seed ")?;
    stderr[at + "--rerun-seed ".len()..]
        .split(|c: char| !c.is_ascii_digit())
        .next()?
        .parse()
        .ok()
}

#[test]
fn verify_rerun_all_catches_a_forged_record_of_any_run() {
    // VER.R7: a record forged in a shard (run 1, not the figure run; every output merged
    // from it, so every hash and every re-derived file agrees) survives a draw that misses
    // it, and is caught by `--rerun all`, which re-executes every run.
    let root = tempfile::tempdir().unwrap();
    let mut opts = options(SMALL, &root.path().join("shard"));
    opts.shard = Some((1, 1));
    reproduce("handstand", &opts).unwrap();
    let sdir = root.path().join("shard/handstand");
    let rec = sdir.join("work/runs/00001.ron");
    let text = std::fs::read_to_string(&rec).unwrap();
    let forged = text.replacen("lens_checks: ", "lens_checks: 1", 1);
    assert_ne!(forged, text);
    std::fs::write(&rec, &forged).unwrap();
    let sm_path = sdir.join("shard.ron");
    let sm_text = std::fs::read_to_string(&sm_path).unwrap();
    let old_sha = qdsega_runset::sha256_hex(text.as_bytes());
    std::fs::write(
        &sm_path,
        sm_text.replace(&old_sha, &qdsega_runset::sha256_hex(forged.as_bytes())),
    )
    .unwrap();
    let merged = root.path().join("merged");
    qdsega_harness::cli::merge(&merged, &[root.path().join("shard")]).unwrap();
    clean(&merged.join("handstand"));
    let m = merged.to_str().unwrap();
    let (code, _, err) = qdsega(&["verify", m, "--only", "handstand", "--rerun", "1"]);
    assert!(code == 0 || code == 1, "the figure run alone: {code}: {err}");
    let (code, _, err) = qdsega(&["verify", m, "--only", "handstand", "--rerun", "all"]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("records.txt.gz: line 3") && err.contains("rerunning run 1"),
        "{err}"
    );
}

#[test]
fn the_rerun_draw_is_seeded_from_entropy_not_from_the_files() {
    // VER.R8: without --rerun-seed the draw's seed comes from the operating system and is
    // printed; two verifies of the same files draw different seeds; --rerun-seed S repeats
    // a draw exactly, also after an unhashed field of run.ron (wall_seconds) was changed;
    // two seeds that pick different runs (by the same seeded draw) pick them from the
    // command line too.
    let root = tempfile::tempdir().unwrap();
    let many = SMALL.replace("count: 2", "count: 8");
    reproduce("handstand", &options(&many, root.path())).unwrap();
    let dir = root.path().join("handstand");
    clean(&dir);
    let r = root.path().to_str().unwrap();
    let verify = |extra: &[&str]| {
        let mut args = vec!["verify", r, "--only", "handstand", "--rerun", "3"];
        args.extend_from_slice(extra);
        let (code, _, err) = qdsega(&args);
        assert!(code == 0 || code == 1, "{code}: {err}");
        err
    };
    let first = verify(&[]);
    let second = verify(&[]);
    let (s1, s2) = (drawn_seed(&first), drawn_seed(&second));
    assert!(s1.is_some() && s2.is_some(), "no seed printed:\n{first}\n{second}");
    assert_ne!(s1, s2, "two draws from the operating system gave one seed");
    let s1 = s1.unwrap().to_string();
    assert_eq!(reran(&verify(&["--rerun-seed", &s1])), reran(&first));
    rewrite(&dir.join("run.ron"), |t| {
        let at = t.find("wall_seconds: ").unwrap() + "wall_seconds: ".len();
        format!("{}9{}", &t[..at], &t[at..])
    });
    assert_eq!(reran(&verify(&["--rerun-seed", &s1])), reran(&first));
    // Two seeds whose draws differ (the draw is a function of the seed alone).
    let cfg: qdsega_harness::reproductions::handstand::HandstandConfig =
        qdsega_runset::config::parse_onto("m", &many, qdsega_harness::reproductions::handstand::DEFAULT_CONFIG)
            .unwrap();
    let plan = qdsega_harness::reproductions::handstand::HandstandPlan::new(cfg);
    let order = qdsega_runset::order(&plan).unwrap();
    let b = (2..100u64)
        .find(|&s| qdsega_runset::rerun_picks(&order, 3, s) != qdsega_runset::rerun_picks(&order, 3, 1))
        .unwrap();
    assert_ne!(
        reran(&verify(&["--rerun-seed", "1"])),
        reran(&verify(&["--rerun-seed", &b.to_string()]))
    );
}

#[test]
fn verify_reports_provenance_and_refuses_dirty_results() {
    // VER.R9: verify prints the manifest's commit, dirty flag and host beside the binary's
    // and warns when they differ; results made by a dirty build exit 3 naming
    // --allow-dirty, which lets them through.
    let root = tempfile::tempdir().unwrap();
    let dir = finished(root.path());
    clean(&dir);
    let forged_commit = "0123456789abcdef0123456789abcdef01234567";
    rewrite(&dir.join("run.ron"), |t| {
        let t = match t.find("commit: ") {
            Some(at) => {
                let end = at + t[at..].find('\n').unwrap();
                format!("{}commit: Some(\"{forged_commit}\"),{}", &t[..at], &t[end..])
            }
            None => t,
        };
        let at = t.find("host: \"").unwrap();
        let end = at + t[at..].find('\n').unwrap();
        format!("{}host: \"elsewhere\",{}", &t[..at], &t[end..])
    });
    let r = root.path().to_str().unwrap();
    let (code, _, err) = qdsega(&["verify", r, "--only", "handstand"]);
    assert!(code == 0 || code == 1, "{code}: {err}");
    assert!(
        err.contains("0123456789ab") && err.contains("elsewhere") && err.contains("warning"),
        "{err}"
    );
    assert!(err.contains(&qdsega_runset::host_name()), "{err}");
    if let Some(mine) = qdsega_runset::build_commit() {
        assert!(err.contains(&mine[..12]), "{err}");
    }
    rewrite(&dir.join("run.ron"), |t| t.replace("dirty: false", "dirty: true"));
    let (code, _, err) = qdsega(&["verify", r, "--only", "handstand"]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("dirty") && err.contains("--allow-dirty"), "{err}");
    let (code, _, err) = qdsega(&["verify", r, "--only", "handstand", "--allow-dirty"]);
    assert!(code == 0 || code == 1, "{code}: {err}");
}

/// The text of `run.ron`'s `shards: [ … ]` field, if it has one.
fn shards_field(text: &str) -> Option<&str> {
    let at = text.find("\n    shards: [")?;
    let end = at + 1 + text[at + 1..].find("\n    ],")? + "\n    ],".len();
    Some(&text[at..end])
}

#[test]
fn a_merged_manifest_keeps_where_each_shard_ran() {
    // VER.R10: a merge of two shards records each shard's commit, dirty flag, host, start,
    // end and wall time in run.ron; verify refuses shards of two commits (exit 3) and
    // verifies a manifest without the field (older results), noting that where its shards
    // ran is unknown.
    let root = tempfile::tempdir().unwrap();
    let parts = common::shards("handstand", root.path(), 2, SMALL);
    let merged = root.path().join("merged");
    qdsega_harness::cli::merge(&merged, &parts).unwrap();
    let dir = merged.join("handstand");
    clean(&dir);
    let text = std::fs::read_to_string(dir.join("run.ron")).unwrap();
    let field = shards_field(&text).unwrap_or_else(|| panic!("no shards in\n{text}"));
    for key in [
        "shard: ",
        "commit: ",
        "dirty: ",
        "host: ",
        "started: ",
        "finished: ",
        "wall_seconds: ",
    ] {
        assert_eq!(field.matches(key).count(), 2, "{key}: {field}");
    }
    let m = merged.to_str().unwrap();
    let (code, _, err) = qdsega(&["verify", m, "--only", "handstand"]);
    assert!(code == 0 || code == 1, "{code}: {err}");
    // The second shard said to have run on another commit.
    let at = text.rfind("commit: ").unwrap();
    let end = at + text[at..].find('\n').unwrap();
    let forged = format!(
        "{}commit: Some(\"ffffffffffffffffffffffffffffffffffffffff\"),{}",
        &text[..at],
        &text[end..]
    );
    std::fs::write(dir.join("run.ron"), &forged).unwrap();
    let (code, _, err) = qdsega(&["verify", m, "--only", "handstand"]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("ffffffffffff") && err.contains("commit"), "{err}");
    // Without the field, as older manifests are.
    std::fs::write(dir.join("run.ron"), text.replace(field, "")).unwrap();
    let (code, _, err) = qdsega(&["verify", m, "--only", "handstand"]);
    assert!(code == 0 || code == 1, "{code}: {err}");
    assert!(err.contains("shard") && err.contains("unknown"), "{err}");
}

#[test]
fn verify_judges_only_the_listed_outputs() {
    // VER.R11: a file of the user's in a results directory (not among the outputs the
    // manifest lists and the writers write) is ignored, and verify says so naming it.
    let root = tempfile::tempdir().unwrap();
    let dir = finished(root.path());
    clean(&dir);
    std::fs::write(dir.join("my-notes.txt"), "what I saw").unwrap();
    assert!(matches!(verify("handstand", root.path()), Verified::Claims(_)));
    let (code, _, err) = qdsega(&["verify", root.path().to_str().unwrap(), "--only", "handstand"]);
    assert!(code == 0 || code == 1, "{code}: {err}");
    assert!(err.contains("my-notes.txt") && err.contains("ignored"), "{err}");
}

#[test]
fn a_refused_run_leaves_no_out_directory() {
    // BAD.R8: a run refused for its config or for its memory creates no --out directory
    // (nor any parent of it); an --out that cannot be created is named as --out.
    let root = tempfile::tempdir().unwrap();
    let cfg = |name: &str, text: &str| {
        let p = root.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_owned()
    };
    let bad = cfg("bad.ron", "(qdsega: (ga: (population: -1)))");
    let big = cfg("big.ron", "(qdsega: (ga: (population: 100000000000)))");
    for (i, c) in [bad, big].iter().enumerate() {
        let out = root.path().join(format!("new{i}/deeper"));
        let (code, _, err) = qdsega(&[
            "reproduce",
            "handstand",
            "--config",
            c,
            "--out",
            out.to_str().unwrap(),
            "-q",
        ]);
        assert_eq!(code, 1, "{err}");
        assert!(
            !root.path().join(format!("new{i}")).exists(),
            "{c}: --out was left behind"
        );
    }
    let file = root.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let out = file.join("sub");
    let (code, _, err) = qdsega(&["reproduce", "reachable", "--out", out.to_str().unwrap(), "-q"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--out"), "{err}");
}

#[test]
fn budget_refusals_name_the_field_that_drives_them() {
    // BAD.R9: work refused for its memory names the config field that drives the estimate,
    // with the file's line, and suggests --jobs only where fewer runs at once would fit
    // (never at --jobs 1); work refused for its time (a million seeds) names its field too.
    let root = tempfile::tempdir().unwrap();
    let p = root.path().join("big.ron");
    std::fs::write(&p, "(\n  qdsega: (ga: (population: 100000000000)),\n)").unwrap();
    let out = root.path().join("out");
    let (code, _, err) = qdsega(&[
        "reproduce",
        "handstand",
        "--jobs",
        "1",
        "-q",
        "--config",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("qdsega.ga.population") && err.contains("big.ron:2"),
        "{err}"
    );
    assert!(!err.contains("--jobs"), "{err}");
    let e = reproduce(
        "handstand",
        &options("(seeds: (first: 1, count: 1000000))", &root.path().join("t")),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("--allow-long") && e.contains("`seeds.count` = 1000000"),
        "{e}"
    );
}

#[test]
fn merging_shards_of_two_configs_names_the_field_that_differs() {
    // RUN.R19: shards of two configs are refused naming the field where the configs differ.
    let root = tempfile::tempdir().unwrap();
    let a = common::shards("handstand", &root.path().join("a"), 2, SMALL);
    let b = common::shards(
        "handstand",
        &root.path().join("b"),
        2,
        &SMALL.replace("count: 2", "count: 3"),
    );
    let e = qdsega_harness::cli::merge(&root.path().join("m"), &[a[0].clone(), b[1].clone()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("another config") && e.contains("seeds.count"), "{e}");
}

#[test]
fn a_records_mismatch_shows_the_differing_line_of_text() {
    // VER.R12: records.txt.gz whose text differs from what the records re-derive (a line
    // with a space added, recompressed, its hash recomputed) is reported with the line of
    // text, not with compressed bytes.
    let root = tempfile::tempdir().unwrap();
    let dir = finished(root.path());
    let gz = std::fs::read(dir.join("records.txt.gz")).unwrap();
    let text = qdsega_runset::manifest::gunzip(&gz, &dir.join("records.txt.gz")).unwrap();
    let forged = text.replacen("(generation:1,", "(generation: 1,", 1);
    assert_ne!(forged, text);
    std::fs::write(
        dir.join("records.txt.gz"),
        qdsega_runset::manifest::gzip(&forged).unwrap(),
    )
    .unwrap();
    rehash(&dir, "records.txt.gz");
    match verify("handstand", root.path()) {
        Verified::Broken(w) => {
            assert!(
                w.contains("records.txt.gz: line 2") && w.contains("generation: 1"),
                "{w}"
            );
            assert!(!w.contains('\u{fffd}'), "{w}");
        }
        Verified::Claims(_) => panic!("a changed records file verified"),
    }
}
