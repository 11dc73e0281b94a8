//! render: `mapf-render` checked by what a person sees. Its PNGs (resvg) are read back and
//! looked at pixel by pixel: obstacles dark, each agent's disc on its start at time 0 and
//! on its goal at the end (looked at off the cell's centre, where the goal's own square
//! is not), collisions red. A real browser (headless Chromium) plays the animated SVG: a
//! screenshot at the start shows the agents on their starts, one after their last move
//! on their goals, one after the loop's length on their starts again.

use crate::util::{bin, require_tool, run};
use mapf_sat::instance::{json, movingai, Instance};
use mapf_sat::render::palette;
use resvg::tiny_skia::Pixmap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

const EMPTY: &[&str] =
    &["--map", "fixtures/empty-8-8.map", "--scen", "fixtures/empty-8-8-random-1.scen", "--agents", "3"];
const OPTIMAL: &str = "fixtures/plans/valid/optimal.json";
/// Pixels per cell of an 8x8 map (800 / 8, at most 60).
const EMPTY_SCALE: f64 = 60.0;

fn root() -> &'static Path {
    crate::util::root()
}

/// Runs mapf-render and returns (exit code, stdout, stderr).
fn render(args: &[&str]) -> (i32, Vec<u8>, String) {
    let out = run(bin("mapf-render").args(args), b"");
    (out.status.code().unwrap_or(-1), out.stdout, String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Renders to a PNG in `dir` and reads it back.
fn png(dir: &Path, args: &[&str]) -> Pixmap {
    let file = dir.join("picture.png");
    let (code, _, stderr) = render(&[args, &["--png", file.to_str().unwrap()]].concat());
    assert_eq!(code, 0, "{args:?}: {stderr}");
    Pixmap::load_png(&file).unwrap()
}

fn rgb(colour: &str) -> [u8; 3] {
    let v = |i: usize| u8::from_str_radix(&colour[i..i + 2], 16).unwrap();
    [v(1), v(3), v(5)]
}

/// The colour at the centre of cell (x, y) at `scale` pixels per cell.
fn at(p: &Pixmap, (x, y): (u32, u32), scale: f64) -> [u8; 3] {
    let px = |c: u32| ((f64::from(c) + 0.5) * scale) as u32;
    let c = p.pixel(px(x), px(y)).unwrap_or_else(|| panic!("({x},{y}) outside the picture"));
    [c.red(), c.green(), c.blue()]
}

/// The colour inside an agent's disc on cell (x, y) but outside a goal's square there:
/// 0.33 cells right of the centre (the disc has radius 0.4 cells, the goal square half a
/// side of 0.25), so a disc that never left its start does not pass for one on its goal.
fn on_disc(p: &Pixmap, (x, y): (u32, u32), scale: f64) -> [u8; 3] {
    let (px, py) = ((f64::from(x) + 0.5 + 0.33) * scale, (f64::from(y) + 0.5) * scale);
    let c = p.pixel(px as u32, py as u32).unwrap_or_else(|| panic!("({x},{y}) outside the picture"));
    [c.red(), c.green(), c.blue()]
}

/// Whether two colours are the same up to `tolerance` per channel.
fn near(a: [u8; 3], b: [u8; 3], tolerance: u8) -> bool {
    a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= tolerance)
}

fn grid(scen: &str, k: usize) -> Instance {
    movingai::load(None, &root().join(scen), Some(k)).unwrap()
}

fn cell(inst: &Instance, v: u32) -> (u32, u32) {
    inst.graph.cell(v).unwrap()
}

/// A real plan: mapf-drive on the 32x32 fixture with 20 agents.
fn real_plan(dir: &Path) -> PathBuf {
    let plan = dir.join("plan.json");
    let out = run(
        bin("mapf-drive")
            .args(["--scen", "fixtures/random-32-32-10-random-1.scen", "--agents", "20", "-q", "-o"])
            .arg(&plan),
        b"",
    );
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    plan
}

#[test]
fn pictures_show_obstacles_dark_and_agents_on_their_starts_then_goals() {
    let dir = tempfile::tempdir().unwrap();
    let plan = real_plan(dir.path());
    let plan_arg = plan.to_str().unwrap();
    let scen = "fixtures/random-32-32-10-random-1.scen";
    let inst = grid(scen, 20);
    let file = mapf_sat::plan::load(&plan, &inst, mapf_sat::plan::Format::Json).unwrap().only().unwrap();
    let makespan = file.plan.makespan().to_string();
    let flags = ["--scen", scen, "--agents", "20", plan_arg];
    // 32 cells: 25 pixels each.
    let scale = 25.0;
    let blocked = match inst.graph.shape() {
        mapf_sat::graph::Shape::Grid { width, passable, .. } => {
            let i = passable.iter().position(|&free| !free).unwrap() as u32;
            (i % width, i / width)
        }
        _ => unreachable!(),
    };
    for view in [&[][..], &["--time", "0"], &["--time", &makespan], &["--animate"]] {
        let p = png(dir.path(), &[&flags[..], view].concat());
        assert!(
            near(at(&p, blocked, scale), rgb(palette::OBSTACLE), 2),
            "{view:?}: blocked cell {blocked:?} is not dark"
        );
    }
    let start = png(dir.path(), &[&flags[..], &["--time", "0"]].concat());
    let end = png(dir.path(), &[&flags[..], &["--time", &makespan]].concat());
    // resvg draws the first frame of an animation: the agents on their starts.
    let first = png(dir.path(), &[&flags[..], &["--animate"]].concat());
    for (i, a) in inst.agents.iter().enumerate() {
        let colour = rgb(palette::colour(i));
        assert_eq!(on_disc(&start, cell(&inst, a.start), scale), colour, "agent {i} at its start at t=0");
        assert_eq!(
            on_disc(&first, cell(&inst, a.start), scale),
            colour,
            "agent {i} at its start in the first frame"
        );
        assert_eq!(
            on_disc(&end, cell(&inst, a.goal), scale),
            colour,
            "agent {i} at its goal at t={makespan}"
        );
    }
    // The whole plan: each goal is a filled square in the agent's colour.
    let whole = png(dir.path(), &flags);
    for (i, a) in inst.agents.iter().enumerate() {
        assert_eq!(at(&whole, cell(&inst, a.goal), scale), rgb(palette::colour(i)), "agent {i}'s goal");
    }
}

#[test]
fn hovering_shows_each_agent_and_the_caption_gives_the_costs() {
    let (code, svg, stderr) = render(&[EMPTY, &[OPTIMAL]].concat());
    assert_eq!((code, stderr.as_str()), (0, ""));
    let svg = String::from_utf8(svg).unwrap();
    assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""), "{svg}");
    for title in [
        "<title>agent 0: cost 6, start (1,4), goal (4,7)</title>",
        "<title>agent 1: cost 4, start (1,0), goal (3,2)</title>",
        "<title>agent 2: cost 6, start (1,6), goal (6,7)</title>",
    ] {
        assert!(svg.contains(title), "{title}");
    }
    assert!(svg.contains(">empty-8-8-random-1: 3 agents</text>"), "{svg}");
    assert!(svg.contains(">sum of costs 16 · makespan 6 · lower bound 16</text>"), "{svg}");
    // Every plan format reads: the same picture from the EECBS file (which claims no bound).
    let (_, eecbs, _) = render(&[EMPTY, &["fixtures/plans/valid/eecbs.txt"]].concat());
    let eecbs = String::from_utf8(eecbs).unwrap();
    assert_eq!(eecbs.replace("no lower bound", "lower bound 16"), svg);
}

#[test]
fn collisions_are_drawn_in_red_and_named() {
    let dir = tempfile::tempdir().unwrap();
    let plan = "fixtures/plans/invalid/eecbs-vertex-conflict.txt";
    let (code, svg, stderr) = render(&[EMPTY, &[plan]].concat());
    assert_eq!(code, 0, "an invalid plan is still drawn");
    assert_eq!(
        stderr,
        "mapf-render: note: the plan is invalid: vertex conflict: agents 0 and 2 both at (1,6) at t=2; 1 collision(s) marked in red\n"
    );
    let svg = String::from_utf8(svg).unwrap();
    assert!(svg.contains("<title>vertex conflict: agents 0 and 2 both at (1,6) at t=2</title>"), "{svg}");
    assert!(svg
        .contains(">1 collision (red); first: vertex conflict: agents 0 and 2 both at (1,6) at t=2</text>"));
    // The red outline sits just inside the cell's left edge, at its time and in the whole plan.
    let red = rgb(palette::CONFLICT);
    let edge = |p: &Pixmap| {
        let c = p.pixel(((1.5 - 0.55) * EMPTY_SCALE) as u32, (6.5 * EMPTY_SCALE) as u32).unwrap();
        [c.red(), c.green(), c.blue()]
    };
    assert_eq!(edge(&png(dir.path(), &[EMPTY, &[plan]].concat())), red);
    assert_eq!(edge(&png(dir.path(), &[EMPTY, &[plan, "--time", "2"]].concat())), red);
    assert_ne!(edge(&png(dir.path(), &[EMPTY, &[plan, "--time", "3"]].concat())), red, "not at t=3");
    // A swap is a bar across its edge.
    let (_, svg, _) = render(&[EMPTY, &["fixtures/plans/invalid/swap-conflict.json"]].concat());
    assert!(String::from_utf8(svg).unwrap().contains("<line "));
}

#[test]
fn a_limit_result_without_a_plan_is_drawn_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let result = dir.path().join("limit.json");
    let scen = ["--scen", "fixtures/random-32-32-10-random-1.scen", "--agents", "20"];
    let out = run(
        bin("mapf-drive").args(scen).args(["--max-delta", "0", "--no-planner", "-q", "-o"]).arg(&result),
        b"",
    );
    assert_eq!(out.status.code(), Some(4));
    let (code, svg, stderr) = render(&[&scen[..], &[result.to_str().unwrap()]].concat());
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("the plan is invalid: no plan: the run stopped at a limit"), "{stderr}");
    let svg = String::from_utf8(svg).unwrap();
    assert!(
        svg.contains(">no plan: stopped at a limit (no plan up to --max-delta 0) · lower bound 474</text>"),
        "{svg}"
    );
}

#[test]
fn graphs_are_drawn_on_a_circle() {
    let dir = tempfile::tempdir().unwrap();
    let g = ["--graph", "fixtures/square-graph.json", "fixtures/plans/valid/graph.json"];
    let (code, svg, _) = render(&g);
    assert_eq!(code, 0);
    let svg = String::from_utf8(svg).unwrap();
    assert_eq!(svg.matches("<title>vertex ").count(), 4);
    // 4 vertices on a circle of radius 1.5 around (2.5, 2.5), vertex 0 at the top,
    // clockwise; 60 pixels per unit. Agent 0 starts at vertex 0, agent 1 at vertex 2.
    let inst = json::load(&root().join("fixtures/square-graph.json"), None).unwrap();
    let start = png(dir.path(), &[&g[..], &["--time", "0"]].concat());
    let end = png(dir.path(), &[&g[..], &["--time", "2"]].concat());
    // Inside the disc (radius 0.45) but outside the goal's square (half a side of 0.28).
    let pixel = |p: &Pixmap, (x, y): (f64, f64)| {
        let c = p.pixel(((x + 0.37) * 60.0) as u32, (y * 60.0) as u32).unwrap();
        [c.red(), c.green(), c.blue()]
    };
    let place = [(2.5, 1.0), (4.0, 2.5), (2.5, 4.0), (1.0, 2.5)];
    for (i, a) in inst.agents.iter().enumerate() {
        assert_eq!(pixel(&start, place[a.start as usize]), rgb(palette::colour(i)), "agent {i} at t=0");
        assert_eq!(pixel(&end, place[a.goal as usize]), rgb(palette::colour(i)), "agent {i} at t=2");
    }
}

#[test]
fn the_svg_and_the_png_are_written_whole_or_not_at_all() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("p.svg");
    let pngf = dir.path().join("p.png");
    let (code, stdout, _) =
        render(&[EMPTY, &[OPTIMAL, "-o", svg.to_str().unwrap(), "--png", pngf.to_str().unwrap()]].concat());
    assert_eq!((code, stdout.len()), (0, 0));
    assert!(std::fs::read_to_string(&svg).unwrap().ends_with("</svg>\n"));
    assert!(Pixmap::load_png(&pngf).is_ok());
    // --png alone writes no SVG to stdout.
    let (_, stdout, _) = render(&[EMPTY, &[OPTIMAL, "--png", pngf.to_str().unwrap()]].concat());
    assert!(stdout.is_empty());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2, "temp files left behind");
    // A PNG or an SVG that cannot be written: exit 2, and the other file is not written
    // either, though it could be.
    let missing = dir.path().join("no-such-dir/p");
    let (svg2, png2) = (dir.path().join("q.svg"), dir.path().join("q.png"));
    for (svg, png, failed) in [(&svg2, &missing, "PNG"), (&missing, &png2, "SVG")] {
        let (code, _, stderr) = render(
            &[EMPTY, &[OPTIMAL, "-o", svg.to_str().unwrap(), "--png", png.to_str().unwrap()]].concat(),
        );
        assert_eq!(code, 2, "{failed}: {stderr}");
        assert!(stderr.starts_with(&format!("mapf-render: error: {}: ", missing.display())), "{stderr}");
        assert!(!svg2.exists() && !png2.exists(), "{failed} failed, but the other file was written");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2, "temp files left behind");
    }
}

#[test]
fn a_den520d_sized_plan_is_drawn_in_under_5_mb() {
    // The size target: den520d (256x257) with 100 agents under 5 MB (and 1 s: speed is
    // measured, not tested; docs/render.md has the real map's figures). The real map is
    // large for a fixture and its plan takes a minute to find, so this one is generated,
    // and harder: each agent zigzags through its own two rows, turning at every step, so
    // each of its 510 steps ends at a corner of the picture; the rows below them are obstacles.
    let dir = tempfile::tempdir().unwrap();
    let (width, height, agents) = (256usize, 257usize, 100usize);
    let mut map = format!("type octile\nheight {height}\nwidth {width}\nmap\n");
    for y in 0..height {
        let row: String = (0..width)
            .map(|x| if y >= 2 * agents && (x * 7 + y * 13) % 5 == 0 { '@' } else { '.' })
            .collect();
        map.push_str(&row);
        map.push('\n');
    }
    // Agent i: from (0, 2i) right and down, right and up, ... to x = 255.
    let path = |i: usize| -> Vec<(usize, usize)> {
        let mut cells = vec![(0, 2 * i)];
        for step in 0..2 * (width - 1) {
            let &(x, y) = cells.last().unwrap();
            cells.push(match step % 4 {
                0 | 2 => (x + 1, y),
                1 => (x, y + 1),
                _ => (x, y - 1),
            });
        }
        cells
    };
    let mut scen = String::from("version 1\n");
    let mut plan = String::new();
    for i in 0..agents {
        let cells = path(i);
        let ((sx, sy), (gx, gy)) = (cells[0], *cells.last().unwrap());
        scen.push_str(&format!(
            "0\tden.map\t{width}\t{height}\t{sx}\t{sy}\t{gx}\t{gy}\t{}\n",
            cells.len() - 1
        ));
        let steps: Vec<String> = cells.iter().map(|(x, y)| format!("({y},{x})")).collect();
        plan.push_str(&format!("Agent {i}: {}->\n", steps.join("->")));
    }
    for (name, text) in [("den.map", &map), ("den-random-1.scen", &scen), ("plan.txt", &plan)] {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let scen = dir.path().join("den-random-1.scen");
    let plan = dir.path().join("plan.txt");
    let instance = ["--scen", scen.to_str().unwrap(), "--agents", "100", plan.to_str().unwrap()];
    let makespan = (2 * (width - 1)).to_string();
    for (view, file) in [
        (&[][..], "plan.svg"),
        (&["--animate"][..], "animated.svg"),
        (&["--time", &makespan][..], "end.svg"),
        (&["--png"][..], "plan.png"),
    ] {
        let out = dir.path().join(file);
        let flag = if view == ["--png"] { &[][..] } else { &["-o"][..] };
        let t0 = std::time::Instant::now();
        let (code, _, stderr) = render(&[&instance[..], view, flag, &[out.to_str().unwrap()]].concat());
        let seconds = t0.elapsed().as_secs_f64();
        assert_eq!((code, stderr.as_str()), (0, ""), "{view:?}");
        let bytes = std::fs::metadata(&out).unwrap().len();
        // Measured, not asserted (a shared machine's timings are no test): docs/render.md.
        eprintln!("den520d-sized, 100 agents, {file}: {bytes} bytes in {seconds:.2} s");
        assert!(bytes < 5 << 20, "{file}: {bytes} bytes, over 5 MB");
    }
}

/// Takes a screenshot of `page` with headless Chromium after `ms` of (virtual) time; the
/// browser is killed after 90 s.
fn screenshot(page: &Path, ms: u64, out: &Path, window: (u32, u32)) -> Pixmap {
    use std::os::unix::process::CommandExt;
    use wait_timeout::ChildExt;
    let profile = tempfile::tempdir().unwrap();
    let mut last = String::new();
    // A browser on a busy machine can fail now and then: one more try before the test does.
    for _ in 0..2 {
        let _ = std::fs::remove_file(out);
        let mut child = Command::new("chromium")
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--hide-scrollbars",
                "--force-device-scale-factor=1",
            ])
            .arg(format!("--user-data-dir={}", profile.path().display()))
            .arg(format!("--screenshot={}", out.display()))
            .arg(format!("--window-size={},{}", window.0, window.1))
            .arg(format!("--virtual-time-budget={ms}"))
            .arg(format!("file://{}", page.display()))
            .stdin(std::process::Stdio::null())
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .process_group(0)
            .spawn()
            .expect("spawn chromium");
        let status = child.wait_timeout(Duration::from_secs(90)).unwrap();
        if status.is_none() {
            // SAFETY: plain syscall on the child's own process group.
            unsafe {
                libc::kill(-(child.id() as i32), libc::SIGKILL);
            }
            let _ = child.wait();
            last = "timed out after 90 s".into();
            continue;
        }
        match Pixmap::load_png(out) {
            Ok(p) => return p,
            Err(e) => {
                let mut stderr = String::new();
                let _ = std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr);
                last = format!("{status:?}, no screenshot ({e}): {stderr}");
            }
        }
    }
    panic!("chromium: {last}");
}

#[test]
fn a_browser_plays_the_animation_from_the_starts_to_the_goals() {
    if !require_tool("chromium") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("animated.svg");
    let (code, _, stderr) = render(&[EMPTY, &[OPTIMAL, "--animate", "-o", svg.to_str().unwrap()]].concat());
    assert_eq!(code, 0, "{stderr}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("<animateTransform") && !text.contains("<script"), "SMIL, no script");
    let inst = grid("fixtures/empty-8-8-random-1.scen", 3);
    // Makespan 6 at 0.5 s a step: 2 steps resting at the starts (1 s), 6 moving (the last
    // move ends at 4 s), 2 resting at the goals, then again: the loop is 5 s. So 0.1 s is
    // at the starts, 4.5 s after the last move at the goals, 5.6 s (after the loop's
    // length) at the starts again.
    let shot = dir.path().join("shot.png");
    let seen = |p: &Pixmap, c| on_disc(p, c, EMPTY_SCALE);
    // On a busy machine the page's timeline can start late (the test suite runs beside
    // it): a moment is shot up to three times until every agent is where it should be,
    // and the asserts below look at the last shot. A still or wrong animation never is.
    let at = |ms: u64, goals: bool| {
        let mut shot_at = screenshot(&svg, ms, &shot, (700, 700));
        for _ in 0..2 {
            let placed = inst.agents.iter().enumerate().all(|(i, a)| {
                let c = cell(&inst, if goals { a.goal } else { a.start });
                near(seen(&shot_at, c), rgb(palette::colour(i)), 8)
            });
            if placed {
                break;
            }
            shot_at = screenshot(&svg, ms, &shot, (700, 700));
        }
        shot_at
    };
    let (start, end, again) = (at(100, false), at(4500, true), at(5600, false));
    for (i, a) in inst.agents.iter().enumerate() {
        let colour = rgb(palette::colour(i));
        let (s, g) = (cell(&inst, a.start), cell(&inst, a.goal));
        assert!(near(seen(&start, s), colour, 8), "agent {i}: {:?} at its start at 0.1 s", seen(&start, s));
        assert!(near(seen(&end, g), colour, 8), "agent {i}: {:?} at its goal at 4.5 s", seen(&end, g));
        // And it has left its start by then (no other agent is there).
        assert!(!near(seen(&end, s), colour, 8), "agent {i} still at its start at 4.5 s");
        assert!(near(seen(&again, s), colour, 8), "agent {i}: {:?} at its start at 5.6 s", seen(&again, s));
        assert!(!near(seen(&again, g), colour, 8), "agent {i} still at its goal at 5.6 s");
    }
}
