use qdsega::engine::*;
use qdsega::handstand::repro::{setup, HandstandConfig};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut cfg = HandstandConfig::default();
    let text = std::fs::read_to_string(&args[1]).unwrap();
    cfg = ron::from_str(&text).unwrap_or(cfg);
    let seeds: u64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(3);
    for seed in 1..=seeds {
        let (body, task, _) = setup(&cfg, &cfg.reference.clone());
        let mut q = Qdsega::new(body, task.clone(), cfg.qdsega.clone(), seed);
        let mut line = String::new();
        while !q.finished() {
            let o = q.generation();
            let best_pop = o.space.actions.iter().map(|a| task.tip_height(a)).fold(f64::MIN, f64::max);
            let best_greedy = o.behaviour.states.iter().map(|a| task.tip_height(a)).fold(f64::MIN, f64::max);
            line += &format!(" {}:{:.1}/{:.1}/{}{}", o.record.generation, best_greedy, best_pop, o.record.q_actions, if o.record.goal_episodes > 0 { "*" } else { "" });
        }
        println!("seed {seed}:{line}");
    }
}
