//! The C ABI (`amb-capi`): the static library is built with neither std
//! nor alloc, a C program compiled by the system C compiler links it and
//! runs 10,000 periods of the paper's design, and its inputs match the std
//! controller's to 1e-12 A; likewise a harmonic design told a wandering
//! frequency every period. The kept header `amb-capi/include/amb.h`
//! declares every exported function and the storage size the library has.

use std::path::{Path, PathBuf};
use std::process::Command;

use amb_rig::config::RigConfig;
use amb_rig::controller::{self, BackendKind, ControllerKind};
use nalgebra::DVector;

fn capi() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../amb-capi")
}

/// Builds the library into its own workspace's `target` folder, named on
/// the command line: wherever `CARGO_TARGET_DIR` points the workspace's
/// build (a shared target folder), the library is found.
fn build_library() -> PathBuf {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "build",
            "--release",
            "--locked",
            "--offline",
            "--manifest-path",
        ])
        .arg(capi().join("Cargo.toml"))
        .arg("--target-dir")
        .arg(capi().join("target"))
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_TARGET_DIR")
        .output()
        .expect("run cargo");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    capi().join("target/release/libamb_capi.a")
}

#[test]
fn the_header_declares_the_rust_functions() {
    let src = std::fs::read_to_string(capi().join("src/lib.rs")).unwrap();
    let header = std::fs::read_to_string(capi().join("include/amb.h")).unwrap();
    let mut names = Vec::new();
    for line in src.lines() {
        if let Some(rest) = line.split("extern \"C\" fn ").nth(1) {
            let name = rest.split('(').next().unwrap();
            if !name.starts_with("amb_") {
                continue; // the personality stub is no part of the API
            }
            names.push(name.to_string());
            assert!(header.contains(&format!(" {name}(")), "amb.h lacks {name}");
        }
    }
    assert_eq!(names.len(), 11, "{names:?}");
    let bytes = |text: &str, pat: &str| -> usize {
        let rest = text.split(pat).nth(1).unwrap();
        let digits: String = rest
            .trim_start()
            .chars()
            .take_while(|c| c.is_ascii_digit())
            .collect();
        digits.parse().unwrap()
    };
    for name in ["AMB_PAPER_BYTES", "AMB_HARMONIC_BYTES"] {
        assert_eq!(
            bytes(&header, &format!("#define {name}")),
            bytes(&src, &format!("pub const {name}: usize =")),
            "{name}"
        );
    }
}

/// Compiles `example` against the library and the kept header, runs it
/// on `dir/design.bin` and `rows` (written as little-endian doubles, a row
/// per period) and returns the inputs it wrote, one per period.
fn replay<const K: usize>(lib: &Path, dir: &Path, example: &str, rows: &[[f64; K]]) -> Vec<f64> {
    let bytes: Vec<u8> = rows
        .iter()
        .flat_map(|v| v.iter().flat_map(|x| x.to_le_bytes()))
        .collect();
    std::fs::write(dir.join("input.bin"), bytes).unwrap();
    let exe = dir.join(example.trim_end_matches(".c"));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = Command::new(cc)
        .args(["-O2", "-std=c11", "-Wall", "-Werror", "-o"])
        .arg(&exe)
        .arg(capi().join("examples").join(example))
        .arg("-I")
        .arg(capi().join("include"))
        .arg(lib)
        .arg("-lm")
        .output()
        .expect("run the C compiler");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = Command::new(&exe)
        .arg(dir.join("design.bin"))
        .arg(dir.join("input.bin"))
        .arg(dir.join("u.bin"))
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    eprint!("C program: {}", String::from_utf8_lossy(&run.stdout));
    let u_c: Vec<f64> = std::fs::read(dir.join("u.bin"))
        .unwrap()
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect();
    assert_eq!(u_c.len(), rows.len());
    u_c
}

/// The harmonic shape from C: a design with a 1x force state at 120 Hz,
/// 10,000 periods of a 120 Hz swing whose measured frequency wanders
/// 118-122 Hz, told to the controller every period (`amb_harmonic_follow`
/// before `amb_harmonic_step`); the std controller, told the same, gives
/// the same inputs to 1e-12 A.
#[test]
fn a_c_program_follows_a_harmonic_design_like_the_std_controller() {
    let lib = build_library();
    let dir = std::env::temp_dir().join(format!("amb-capi-h-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = RigConfig::from_toml(
        "[controller.harmonic]\nfundamental_hz = 120.0\nharmonics = [{ order = 1, side = \"input\" }]\nw = [1.0]\n",
    )
    .unwrap();
    let artefact = amb_rig::export::artefact(&cfg, ControllerKind::OfMpc).unwrap();
    assert_eq!(artefact.dims.nd, 3);
    std::fs::write(dir.join("design.bin"), artefact.to_bytes()).unwrap();
    let ryf: Vec<[f64; 3]> = (0..10_000)
        .map(|k| {
            let t = k as f64 * 200e-6;
            let f = 120.0 + 2.0 * (t * 3.0).sin();
            let y = 3e-5 * (std::f64::consts::TAU * 120.0 * t).sin() + 3e-4 * (t * 5.0).cos();
            let r = if (k / 2500) % 2 == 1 { 5e-5 } else { 0.0 };
            [r, y, f]
        })
        .collect();
    let u_c = replay(&lib, &dir, "replay_harmonic.c", &ryf);
    let mut std_ctl = controller::build(&cfg, ControllerKind::OfMpc, BackendKind::Fast).unwrap();
    let mut u = DVector::zeros(1);
    let (mut worst, mut bound) = (0.0f64, 0);
    for (&[r, y, f], &uc) in ryf.iter().zip(&u_c) {
        assert!(amb_core::traits::Control::follow(&mut std_ctl, f));
        let st = std_ctl.step(
            &DVector::from_element(1, r),
            &DVector::from_element(1, y),
            &mut u,
        );
        worst = worst.max((u[0] - uc).abs());
        bound += usize::from(st.solve.outcome == amb_core::traits::SolveOutcome::Optimal);
    }
    eprintln!(
        "harmonic: largest |u_std - u_C| = {worst:e} A over {} periods, {bound} with an active bound",
        ryf.len()
    );
    assert!(worst <= 1e-12, "{worst}");
    assert!(bound > 100, "{bound}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_c_program_runs_the_design_like_the_std_controller() {
    let lib = build_library();
    let dir = std::env::temp_dir().join(format!("amb-capi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = RigConfig::default();
    let artefact = amb_rig::export::artefact(&cfg, ControllerKind::OfMpc).unwrap();
    std::fs::write(dir.join("design.bin"), artefact.to_bytes()).unwrap();
    // 10,000 periods: a slow 0.45 mm swing (the bounds bind near its
    // peaks), noise, reference steps, a NaN and an out-of-range reading
    let mut ry: Vec<[f64; 2]> = Vec::new();
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    for k in 0..10_000 {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let noise = ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 4e-6;
        let mut y = 4.5e-4 * (k as f64 / 300.0).sin() + noise;
        if k == 4321 {
            y = f64::NAN;
        }
        if k == 7000 {
            y = 2e-3;
        }
        let r = if (k / 1000) % 2 == 1 { 1e-4 } else { 0.0 };
        ry.push([r, y]);
    }
    let u_c = replay(&lib, &dir, "replay.c", &ry);
    let mut std_ctl = controller::build(&cfg, ControllerKind::OfMpc, BackendKind::Fast).unwrap();
    let mut u = DVector::zeros(1);
    let (mut worst, mut bound) = (0.0f64, 0);
    for (&[r, y], &uc) in ry.iter().zip(&u_c) {
        let st = std_ctl.step(
            &DVector::from_element(1, r),
            &DVector::from_element(1, y),
            &mut u,
        );
        worst = worst.max((u[0] - uc).abs());
        bound += usize::from(st.solve.outcome == amb_core::traits::SolveOutcome::Optimal);
    }
    eprintln!(
        "largest |u_std - u_C| = {worst:e} A over {} periods, {bound} with an active bound",
        ry.len()
    );
    assert!(worst <= 1e-12, "{worst}");
    assert!(bound > 100, "{bound}");
    let _ = std::fs::remove_dir_all(&dir);
}
