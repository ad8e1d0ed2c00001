//! Every plot the rig draws, rendered by `amb-rig reproduce`: each PNG has
//! an SVG beside it, and the SVG's texts (titles, axis labels, legends,
//! reference marks, tick numbers) are there and use only characters the
//! shipped font has glyphs for. The font is read here directly with
//! ab_glyph, independently of the rig's own check.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use ab_glyph::{Font, FontRef};

static FONT: &[u8] = include_bytes!("../../amb-figure/assets/fonts/DejaVuSans.ttf");

/// The `<text>` contents of an SVG written by plotters, entities decoded.
fn svg_texts(svg: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(start) = rest.find("<text") {
        rest = &rest[start..];
        let Some(open_end) = rest.find('>') else {
            break;
        };
        let Some(close) = rest.find("</text>") else {
            break;
        };
        let raw = &rest[open_end + 1..close];
        out.push(
            raw.replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&quot;", "\"")
                .replace("&apos;", "'")
                .replace("&#39;", "'")
                .replace("&amp;", "&")
                .trim()
                .to_string(),
        );
        rest = &rest[close + 7..];
    }
    out
}

fn files(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files(&p, ext, out);
        } else if p.extension().is_some_and(|x| x == ext) {
            out.push(p);
        }
    }
}

#[test]
fn every_plot_has_an_svg_with_text_the_font_can_draw() {
    let dir = std::env::temp_dir().join(format!("amb-plots-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(["reproduce", "-q", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let mut pngs = Vec::new();
    files(&dir, "png", &mut pngs);
    // fig3 x2, fig4 x3 + overlay, fig5 x2 + overlay, fig7, analysis, three
    // rotor scenarios x (traces + orbits) x 2 architectures, run-up peaks
    assert!(pngs.len() >= 24, "{} plots: {pngs:?}", pngs.len());

    let font = FontRef::try_from_slice(FONT).unwrap();
    let mut all: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for png in &pngs {
        let bytes = std::fs::read(png).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{png:?}");
        let svg_path = png.with_extension("svg");
        let svg = std::fs::read_to_string(&svg_path)
            .unwrap_or_else(|e| panic!("{svg_path:?} beside {png:?}: {e}"));
        let texts = svg_texts(&svg);
        let name = png.file_stem().unwrap().to_string_lossy().to_string();
        // a title, an x and a y label with units on every panel, ticks
        let with_units = texts
            .iter()
            .filter(|t| t.contains('[') && t.ends_with(']'))
            .count();
        assert!(with_units >= 2, "{name}: axis labels {texts:?}");
        assert!(
            texts
                .iter()
                .filter(|t| t.trim().parse::<f64>().is_ok())
                .count()
                >= 8,
            "{name}: tick labels {texts:?}"
        );
        assert!(
            texts.iter().all(|t| !t.trim().is_empty()),
            "{name}: empty text"
        );
        for t in &texts {
            let missing: Vec<char> = t
                .chars()
                .filter(|&c| !c.is_whitespace() && font.glyph_id(c).0 == 0)
                .collect();
            assert!(missing.is_empty(), "{name}: {t:?} lacks glyphs {missing:?}");
        }
        all.insert(name, texts);
    }

    let has = |plot: &str, text: &str| {
        let texts = all.get(plot).unwrap_or_else(|| panic!("no plot {plot}"));
        assert!(
            texts.iter().any(|t| t.contains(text)),
            "{plot}: no text containing {text:?} in {texts:?}"
        );
    };
    // the figures the issue asked for, by what they must show
    has("fig3_noisy", "fig3: noisy (of-mpc)");
    has("fig3_noisy", "nominal k_i i_d + F_ext");
    has("fig3_noisy", "from the force law (eq 2)");
    has("fig3_noisy", "estimated d_hat (Kalman)");
    has("fig3_noisy", "RMS of the sensor");
    has("fig3_noisy", "coil currents");
    has("fig4", "offset before the step removed");
    has("fig4", "estimated, 0.4 A");
    has("fig5", "2 N load");
    has("fig5", "control current of both controllers");
    has("fig7_load_staircase", "applied load F [N]");
    has("fig7_load_staircase", "paper: about 97 %");
    has("sensitivity", "zone A");
    has("sensitivity", "D: above 14.0 dB");
    has("sensitivity", "PM ");
    has("sensitivity", "GM ");
    has("sensitivity", "180°");
    has("rotor-runup_centralised_orbit", "backup clearance 0.30 mm");
    has("rotor-runup_centralised_orbit", "rpm");
    has("rotor-runup_centralised", "bearing B: displacement");
    has("rotor-runup_peak", "stability limit");
    if std::env::var_os("AMB_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
}
