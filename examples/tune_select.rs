//! The selection rule of a study's search applied to a tune's `trials.csv`
//! (`qdsega_harness::tune::select`): every trial of the last rung, ranked, the first
//! selected.
//!
//! ```text
//! cargo run --release --example tune_select -- TRIALS.csv LAST_RUNG CLAIM,… OUT.csv [CONFIG.ron EXTRA]
//! ```
//!
//! CLAIM,… are the objective's claim columns, the objective's first. With CONFIG.ron, the
//! selected trial's config for the handstand family is written there too: the built-in
//! handstand config (the family's base) with the trial's values (the columns after `runs` up
//! to the first claim) and then the partial config EXTRA merged over it.
//! Files are written whole (temporary file, renamed).

use std::path::Path;

use anyhow::{ensure, Context};

use qdsega_harness::tune::select::{rank, trial_config};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    ensure!(
        args.len() == 4 || args.len() == 6,
        "usage: tune_select TRIALS.csv LAST_RUNG CLAIM,… OUT.csv [CONFIG.ron EXTRA]"
    );
    let text = std::fs::read_to_string(&args[0]).with_context(|| args[0].clone())?;
    let last: usize = args[1].parse().context("LAST_RUNG is a rung's index")?;
    let claims: Vec<&str> = args[2].split(',').collect();
    let ranked = rank(&text, &claims, last).map_err(|e| anyhow::anyhow!("{}: {e}", args[0]))?;
    ensure!(!ranked.is_empty(), "{}: no trial reached rung {last}", args[0]);
    let out = Path::new(&args[3]);
    let tmp = out.with_extension("csv.tmp");
    {
        let mut w = csv::Writer::from_path(&tmp).with_context(|| tmp.display().to_string())?;
        for r in &ranked {
            w.serialize(r)?;
        }
        w.flush()?;
    }
    std::fs::rename(&tmp, out).with_context(|| out.display().to_string())?;
    eprintln!(
        "wrote {} ({} trials; selected: trial {})",
        out.display(),
        ranked.len(),
        ranked[0].trial
    );
    if let [.., config, extra] = &args[..] {
        if args.len() == 6 {
            let shipped: qdsega_harness::reproductions::handstand::HandstandConfig =
                qdsega_runset::config::parse("built-in", qdsega_harness::reproductions::handstand::DEFAULT_CONFIG)?;
            let base = qdsega_runset::config::config_text(&shipped);
            let cfg = trial_config(&text, ranked[0].trial, claims[0], &base, extra)
                .map_err(|e| anyhow::anyhow!("{}: {e}", args[0]))?;
            let tmp = Path::new(config).with_extension("ron.tmp");
            std::fs::write(&tmp, format!("{cfg}\n")).with_context(|| tmp.display().to_string())?;
            std::fs::rename(&tmp, config).with_context(|| config.clone())?;
            eprintln!("wrote {config} (trial {}'s values)", ranked[0].trial);
        }
    }
    Ok(())
}
