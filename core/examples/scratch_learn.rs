use zcoach_core::protocol::StudyConfig;
use zcoach_core::session::run_session;
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;
fn main() {
    let model = std::env::args().nth(1).unwrap_or("proximal".into());
    let text = format!("[learning]\nmodel = \"{model}\"\n");
    let config: StudyConfig = toml::from_str(&text).unwrap();
    let track = Track::default_circuit();
    let car = VehicleParams::default();
    for i in 1..=8 {
        let id = format!("P-{i:02}");
        let r = run_session(&track, &car, &config, &id, None, |_| {});
        let mut line = format!(
            "{id} {:?} best {:?}:",
            r.condition,
            r.skill.map(|s| s.skill)
        );
        for t in &r.trials {
            let p = t.profile_at_start.proficiency;
            line += &format!(
                " [{} {:.2}/{:.2}/{:.2} {}]",
                t.plan.mode.name(),
                p.steer,
                p.throttle,
                p.brake,
                t.lap_time.map_or("-".into(), |l| format!("{l:.0}"))
            );
        }
        println!("{line}");
    }
}
