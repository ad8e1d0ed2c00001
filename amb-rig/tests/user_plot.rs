//! A run of a user's own controller and plant configuration, through the
//! library runner, plotted with the rig's panels (`plot_samples`).

use amb_plants::one_dof::OneDofConfig;
use amb_plants::Schedule;
use amb_rig::config::RigConfig;
use amb_rig::controller::{self, BackendKind, ControllerKind};
use amb_rig::output::plot::plot_samples;
use amb_rig::scenario::PlotLayout;

#[test]
fn a_users_run_plots_with_the_rigs_panels() {
    let cfg = RigConfig::default();
    let mut ctl = controller::build(&cfg, ControllerKind::OfMpc, BackendKind::Fast).unwrap();
    let plant = OneDofConfig {
        disturbance_current: Schedule::step_at(0.05, 0.0, 0.2).unwrap(),
        ..cfg.one_dof_config()
    };
    let run = amb_rig::runner::run(&mut ctl, plant, cfg.controller.ts, 0.3, 0.0).unwrap();
    assert_eq!(run.samples.len(), 1500);
    let dir = std::env::temp_dir().join(format!("amb-user-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, layout) in [
        ("disturbance.png", PlotLayout::Disturbance),
        ("staircase.png", PlotLayout::LoadStaircase),
        ("bias.png", PlotLayout::BiasSweep),
    ] {
        let path = dir.join(name);
        plot_samples(
            &path,
            "my controller: 0.2 A step",
            &cfg,
            &run.samples,
            layout,
        )
        .unwrap();
        let png = std::fs::read(&path).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}");
        assert!(png.len() > 10_000, "{name}: {} bytes", png.len());
    }
    if std::env::var_os("AMB_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
}
