//! animation.gif: a 2D fluid run that writes snapshots draws one frame per snapshot, all of one
//! size, about 800 pixels wide; a run without snapshots, without plots or in 3D draws none.

use crate::common;

use std::path::Path;

use common::{fluid_case, run_in_dir};
use sph::case::Override;

/// The (width, height) of every frame of a GIF, and the GIF's own size.
fn frames(path: &Path) -> (Vec<(u16, u16)>, (u16, u16)) {
    let file = std::fs::File::open(path).unwrap();
    let mut decoder = gif::DecodeOptions::new().read_info(file).unwrap();
    let screen = (decoder.width(), decoder.height());
    let mut sizes = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!((frame.left, frame.top), (0, 0), "whole frames");
        sizes.push((frame.width, frame.height));
    }
    (sizes, screen)
}

/// The (time, file) entries of a .pvd.
fn listed(pvd: &Path) -> usize {
    std::fs::read_to_string(pvd)
        .unwrap()
        .matches("<DataSet ")
        .count()
}

#[test]
fn a_2d_fluid_run_with_snapshots_draws_one_frame_per_snapshot() {
    let dir = tempfile::tempdir().unwrap();
    // Snapshots at t = 0, 0.01, 0.02 and 0.03 (the end), 10 x 20 fluid particles.
    let case = fluid_case(&["output.plots=true"]);
    run_in_dir(&case, dir.path()).unwrap();
    let snapshots = listed(&dir.path().join("poiseuille.pvd"));
    assert_eq!(snapshots, 4);
    let (sizes, screen) = frames(&dir.path().join("animation.gif"));
    assert_eq!(sizes.len(), snapshots, "one frame per snapshot");
    assert!(
        sizes.iter().all(|&s| s == screen),
        "{sizes:?} in {screen:?}"
    );
    assert_eq!(screen.0, 800);
    assert!((300..=900).contains(&screen.1), "{screen:?}");
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn frames_colour_the_flow_by_speed_and_the_walls_grey() {
    let dir = tempfile::tempdir().unwrap();
    run_in_dir(&fluid_case(&["output.plots=true"]), dir.path()).unwrap();
    let file = std::fs::File::open(dir.path().join("animation.gif")).unwrap();
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(file).unwrap();
    let mut pictures = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        pictures.push(frame.buffer.to_vec());
    }
    // Pixels within 3 of `near` in each channel.
    let count = |picture: &[u8], near: [u8; 3]| {
        let close = |p: &&[u8]| (0..3).all(|k| p[k].abs_diff(near[k]) <= 3);
        picture.chunks_exact(4).filter(close).count()
    };
    for (k, picture) in pictures.iter().enumerate() {
        // The walls' grey.
        assert!(
            count(picture, [165; 3]) > 1000,
            "frame {k}: boundary particles"
        );
    }
    // At rest the fluid is all the bottom of the scale (viridis' dark purple); at the end, most
    // of it is brighter.
    let purple = [68, 1, 84];
    let (first, last) = (&pictures[0], pictures.last().unwrap());
    assert!(count(first, purple) > 10_000, "{}", count(first, purple));
    assert!(count(last, purple) < count(first, purple) / 2);
    assert_ne!(first, last);
}

#[test]
fn runs_without_snapshots_plots_or_a_second_dimension_draw_no_animation() {
    for sets in [
        &["output.interval=0"][..],
        &["output.vtk=false"],
        &["output.plots=false"],
    ] {
        let dir = tempfile::tempdir().unwrap();
        run_in_dir(&fluid_case(sets), dir.path()).unwrap();
        assert!(!dir.path().join("animation.gif").exists(), "{sets:?}");
    }
    let text = sph::base::bundled::Bundled::find("poiseuille-3d")
        .unwrap()
        .text;
    let sets = [
        "particles.dx=1e-4",
        "domain.max=[1e-3, 1e-3, 1e-3]",
        "time.end=0.1",
        "output.interval=0.05",
        "analytic.times=[0.05]",
    ];
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let case = sph::Case::parse(text, "poiseuille-3d", &overrides).unwrap();
    let dir = tempfile::tempdir().unwrap();
    run_in_dir(&case, dir.path()).unwrap();
    assert!(listed(&dir.path().join("poiseuille-3d.pvd")) == 3);
    assert!(!dir.path().join("animation.gif").exists(), "3D");
}
