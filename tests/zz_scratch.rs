use std::path::Path;
use trackdyn::engine::{Workspace, evaluate};
use trackdyn::scenario::Scenario;
#[test]
fn probe() {
    let sc = Scenario::load(Path::new("scenarios/atv_default_static_15kN.ron")).unwrap();
    let p = sc.prepare().unwrap();
    let mut ws = Workspace::new(&p.mechanism);
    evaluate(&p.mechanism, &p.initial, &mut ws);
    for refresh in [true, false] {
        ws.refresh_pairs = refresh;
        let t = std::time::Instant::now();
        for _ in 0..2000 {
            evaluate(&p.mechanism, &p.initial, &mut ws);
        }
        println!(
            "refresh {refresh}: {:.1} us per evaluate",
            t.elapsed().as_secs_f64() / 2000.0 * 1e6
        );
    }
    let mut m = p.mechanism.clone();
    m.contact = None;
    let mut ws = Workspace::new(&m);
    let t = std::time::Instant::now();
    for _ in 0..2000 {
        evaluate(&m, &p.initial, &mut ws);
    }
    println!(
        "no contacts: {:.1} us",
        t.elapsed().as_secs_f64() / 2000.0 * 1e6
    );
}
