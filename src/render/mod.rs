//! Pictures of plans: an SVG of the whole plan, of one time step, or animated, and a PNG
//! of any of them (rasterised by resvg).
//!
//! [`svg`] draws the map (blocked cells dark) or the graph (vertices on a circle, see
//! `layout`), then each agent in its own colour (`palette`: 20 distinct, then again):
//! - [`View::Plan`]: its path as a line, its start as a hollow square, its goal as a
//!   filled one;
//! - [`View::At`]: its goal, and a disc where it is at that time;
//! - [`View::Animate`]: its goal, and a disc that moves step by step while a time label
//!   counts up, looping with no script (SMIL, see `timeline`).
//!
//! Hovering an agent shows its number and cost (an SVG `<title>`). Collisions
//! ([`crate::validate::collisions::conflicts`]) are marked in red on their cell (a swap:
//! across its edge), with their time, and named in their `<title>`; [`View::At`] and
//! [`View::Animate`] show each at its time only. A caption names the instance and gives
//! the sum of costs, the makespan and the lower bound. `png` (feature `png`) rasterises
//! an SVG; for an animation that is its first frame (resvg does not play SMIL).
//!
//! Sizes: one unit is one cell; the SVG is about 800 pixels across (2 to 60 per cell).
//! The picture holds only each path's corners and each animation's changes, so den520d
//! (256x257) with 100 agents is a few hundred kilobytes (docs/render.md).

mod layout;
pub mod palette;
mod timeline;

pub use layout::{num as svg_number, MAX_GRAPH_VERTICES};

use crate::graph::{Shape, Vertex};
use crate::instance::{Instance, Origin};
use crate::plan::file::PlanFile;
use crate::plan::{Algorithm, Status};
use crate::validate::collisions::Conflict;
use layout::{num, Layout};
use std::fmt::Write as _;
use timeline::{Timeline, HOLD};

/// What to draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum View {
    /// The whole plan: every path, start and goal.
    Plan,
    /// The positions at one time step.
    At(usize),
    /// The agents moving, looping; `step` seconds per time step.
    Animate {
        /// Seconds per time step.
        step: f64,
    },
}

/// Why a picture could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// A JSON graph too large to draw vertex by vertex.
    #[error("the graph has {vertices} vertices; mapf-render draws graphs of at most {MAX_GRAPH_VERTICES}")]
    TooLarge {
        /// The graph's vertices.
        vertices: usize,
    },
    /// resvg could not rasterise the SVG (a bug: mapf-render wrote it).
    #[error("rasterising the SVG failed: {0}")]
    Png(String),
}

/// Returns the picture of `file`'s plan on `instance` as an SVG document, with
/// `conflicts` (from [`crate::validate::collisions::conflicts`]) marked.
///
/// # Errors
/// [`RenderError::TooLarge`] for a JSON graph of more than [`MAX_GRAPH_VERTICES`].
pub fn svg(
    instance: &Instance,
    file: &PlanFile,
    conflicts: &[Conflict],
    view: View,
) -> Result<String, RenderError> {
    let layout = Layout::new(&instance.graph)?;
    let plan = &file.plan;
    let makespan = plan.makespan() as usize;
    let timeline = match view {
        View::Animate { step } => Some(Timeline::new(makespan, step)),
        _ => None,
    };
    let font = 13.0 / layout.scale;
    let lines = if conflicts.is_empty() { 2.0 } else { 3.0 };
    let caption_height = font * (1.5 * lines + 0.8);
    // Wide enough for the caption on small maps.
    let width = layout.width.max(520.0 / layout.scale);
    let height = layout.height + caption_height;
    let mut out = String::with_capacity(1 << 16);
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" \
         font-family=\"DejaVu Sans, Arial, sans-serif\">",
        (width * layout.scale).ceil(),
        (height * layout.scale).ceil(),
        num(width),
        num(height),
    );
    let caption = caption(instance, file, conflicts);
    let _ = writeln!(out, "<title>{}</title>", escape(&caption.join("; ")));
    let _ = writeln!(out, "<rect width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>", num(width), num(height));
    background(&mut out, instance, &layout);
    agents(&mut out, instance, file, &layout, view, timeline.as_ref());
    for c in conflicts {
        let shown = match view {
            View::At(t) => c.time == t,
            _ => true,
        };
        if shown {
            conflict(&mut out, c, &layout, font, timeline.as_ref());
        }
    }
    // The caption, below the drawing.
    let y0 = layout.height + font * 1.4;
    for (i, line) in caption.iter().enumerate() {
        let fill = if i == 2 { palette::CONFLICT } else { "#000000" };
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"{}\" font-size=\"{}\" fill=\"{fill}\">{}</text>",
            num(font * 0.6),
            num(y0 + font * 1.5 * i as f64),
            num(font),
            escape(line)
        );
    }
    // The time, right of the caption: one label per step in an animation, each shown in its step.
    let clock = |out: &mut String, t: usize, attributes: &str, inner: &str| {
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"end\"{attributes}>{inner}t = {t}</text>",
            num(width - font * 0.6),
            num(y0),
            num(font * 1.2)
        );
    };
    match (&timeline, view) {
        (Some(tl), _) => {
            for t in 0..=makespan {
                let from = if t == 0 { -(HOLD as f64) } else { t as f64 };
                let to = if t == makespan { (makespan + HOLD) as f64 } else { t as f64 + 1.0 };
                let hidden = if t == 0 { "" } else { " visibility=\"hidden\"" };
                clock(&mut out, t, hidden, &tl.window(from, to));
            }
        }
        (None, View::At(t)) => clock(&mut out, t, "", ""),
        _ => {}
    }
    out.push_str("</svg>\n");
    Ok(out)
}

/// What is drawn of every agent, layer by layer, so that no agent's goal or disc is
/// hidden under another agent's path or goal.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Layer {
    /// The path, a line through its cells.
    Path,
    /// The start, a hollow square.
    Start,
    /// The goal, a filled square.
    Goal,
    /// The agent itself, a disc where it is at the time shown (or moving).
    Disc,
}

/// Draws the agents, each element in a group whose `<title>` names the agent and its cost.
fn agents(
    out: &mut String,
    instance: &Instance,
    file: &PlanFile,
    layout: &Layout,
    view: View,
    timeline: Option<&Timeline>,
) {
    let plan = &file.plan;
    let radius = layout.px(4.0, if layout.grid { 0.4 } else { 0.45 });
    let layers: &[Layer] = match view {
        View::Plan => &[Layer::Path, Layer::Start, Layer::Goal],
        View::At(_) | View::Animate { .. } => &[Layer::Goal, Layer::Disc],
    };
    for &layer in layers {
        for (agent, path) in plan.paths.iter().enumerate() {
            let Some(a) = instance.agents.get(agent) else { continue };
            let colour = palette::colour(agent);
            let _ = write!(
                out,
                "<g><title>agent {agent}: cost {}, start {}, goal {}</title>",
                plan.cost(agent),
                instance.vertex_name(a.start),
                instance.vertex_name(a.goal)
            );
            let square = |out: &mut String, v: Vertex, side: f64, fill: bool| {
                let (x, y) = layout.at(v);
                let paint = if fill {
                    format!("fill=\"{colour}\"")
                } else {
                    format!("fill=\"none\" stroke=\"{colour}\" stroke-width=\"{}\"", num(side / 6.0))
                };
                let _ = write!(
                    out,
                    "<rect x=\"{}\" y=\"{}\" width=\"{s}\" height=\"{s}\" {paint}/>",
                    num(x - side / 2.0),
                    num(y - side / 2.0),
                    s = num(side)
                );
            };
            match (layer, view) {
                (Layer::Path, _) => {
                    let mut points: Vec<String> = corners(path, layout)
                        .iter()
                        .map(|&(_, (x, y))| format!("{},{}", num(x), num(y)))
                        .collect();
                    points.dedup();
                    let _ = write!(
                        out,
                        "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"{}\" \
                         stroke-linejoin=\"round\" stroke-linecap=\"round\" opacity=\"0.85\"/>",
                        points.join(" "),
                        num(layout.px(2.0, 0.25))
                    );
                }
                (Layer::Start, _) => square(out, a.start, 2.0 * radius * 0.9, false),
                (Layer::Goal, _) => square(out, a.goal, radius * 1.25, true),
                (Layer::Disc, View::At(t)) => {
                    if let Some(v) = plan.position(agent, t) {
                        circle(out, layout.at(v), radius, &format!("fill=\"{colour}\""), "");
                    }
                }
                (Layer::Disc, _) => {
                    let points = corners(path, layout);
                    if let (Some(tl), Some(&(_, (x, y)))) = (timeline, points.first()) {
                        let _ = write!(
                            out,
                            "<circle r=\"{}\" fill=\"{colour}\" transform=\"translate({} {})\">{}</circle>",
                            num(radius),
                            num(x),
                            num(y),
                            tl.motion(&points)
                        );
                    }
                }
            }
            out.push_str("</g>\n");
        }
    }
}

/// Returns the caption's lines: instance and agents; costs and bound; collisions.
fn caption(instance: &Instance, file: &PlanFile, conflicts: &[Conflict]) -> Vec<String> {
    let plan = &file.plan;
    let name = match &instance.origin {
        Origin::MovingAi { scen, .. } | Origin::Json { path: scen } => {
            scen.file_stem().map_or_else(|| scen.display().to_string(), |s| s.to_string_lossy().into_owned())
        }
        Origin::Memory => "instance".to_owned(),
    };
    let k = instance.agents.len();
    let mut lines = vec![format!("{name}: {k} agent{}", if k == 1 { "" } else { "s" })];
    let bound = match (plan.claims.lower_bound, plan.claims.algorithm) {
        (Some(lb), Some(Algorithm::Makespan)) => format!("makespan lower bound {lb}"),
        (Some(lb), _) => format!("lower bound {lb}"),
        (None, _) => "no lower bound".to_owned(),
    };
    let costs = format!("sum of costs {} · makespan {} · {bound}", plan.sum_of_costs(), plan.makespan());
    lines.push(match &plan.claims.status {
        Status::Solved => costs,
        Status::Limit { reason } if plan.paths.is_empty() => {
            format!("no plan: stopped at a limit ({reason}) · {bound}")
        }
        Status::Limit { reason } => format!("best plan at a limit ({reason}): {costs}"),
    });
    if let Some(first) = conflicts.first() {
        let n = conflicts.len();
        lines.push(format!(
            "{n} collision{} (red); first: {}",
            if n == 1 { "" } else { "s" },
            first.violation
        ));
    }
    lines
}

/// Draws the grid (blocked cells, and cell lines when cells are large) or the graph
/// (edges and vertices).
fn background(out: &mut String, instance: &Instance, layout: &Layout) {
    let graph = &instance.graph;
    match graph.shape() {
        Shape::Grid { .. } => {
            if layout.scale >= 8.0 {
                let _ = writeln!(
                    out,
                    "<defs><pattern id=\"cells\" width=\"1\" height=\"1\" patternUnits=\"userSpaceOnUse\">\
                     <path d=\"M1 0V1H0\" fill=\"none\" stroke=\"#dddddd\" stroke-width=\"{}\"/></pattern></defs>\
                     <rect width=\"{}\" height=\"{}\" fill=\"url(#cells)\"/>",
                    num(1.0 / layout.scale),
                    num(layout.width),
                    num(layout.height)
                );
            }
            let _ =
                writeln!(out, "<path d=\"{}\" fill=\"{}\"/>", layout::obstacles(graph), palette::OBSTACLE);
            let _ = writeln!(
                out,
                "<rect width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"/>",
                num(layout.width),
                num(layout.height),
                palette::OBSTACLE,
                num(layout.px(1.0, 0.0))
            );
        }
        Shape::Explicit { edges } => {
            let mut d = String::new();
            for &(u, v) in edges {
                let ((x0, y0), (x1, y1)) = (layout.at(u), layout.at(v));
                let _ = write!(d, "M{} {}L{} {}", num(x0), num(y0), num(x1), num(y1));
            }
            let _ = writeln!(
                out,
                "<path d=\"{d}\" stroke=\"#999999\" stroke-width=\"{}\"/>",
                num(layout.px(1.5, 0.06))
            );
            for v in 0..graph.num_vertices() as Vertex {
                let paint = format!(
                    "fill=\"#ffffff\" stroke=\"{}\" stroke-width=\"{}\"",
                    palette::OBSTACLE,
                    num(layout.px(1.0, 0.05))
                );
                circle(out, layout.at(v), layout.px(5.0, 0.5), &paint, &format!("<title>vertex {v}</title>"));
            }
            out.push('\n');
        }
    }
}

/// Draws one collision: a red outline on its vertex (a swap: a red bar across its edge)
/// and its time beside it, named in its `<title>`; in an animation, shown around its time.
fn conflict(out: &mut String, c: &Conflict, layout: &Layout, font: f64, timeline: Option<&Timeline>) {
    let stroke = num(layout.px(2.5, 0.12));
    let red = palette::CONFLICT;
    let (hidden, window) = match timeline {
        Some(tl) => (" visibility=\"hidden\"", tl.window(c.time as f64 - 1.0, c.time as f64 + 1.0)),
        None => ("", String::new()),
    };
    let _ = write!(out, "<g{hidden}>{window}<title>{}</title>", escape(&c.violation.to_string()));
    let (x, y) = match c.vertices.as_slice() {
        [v] => {
            let (x, y) = layout.at(*v);
            let r = layout.px(8.0, 0.55);
            if layout.grid {
                let _ = write!(
                    out,
                    "<rect x=\"{}\" y=\"{}\" width=\"{s}\" height=\"{s}\" fill=\"none\" stroke=\"{red}\" stroke-width=\"{stroke}\"/>",
                    num(x - r),
                    num(y - r),
                    s = num(2.0 * r)
                );
            } else {
                circle(
                    out,
                    (x, y),
                    r,
                    &format!("fill=\"none\" stroke=\"{red}\" stroke-width=\"{stroke}\""),
                    "",
                );
            }
            (x + r, y - r)
        }
        [u, v, ..] => {
            let ((x0, y0), (x1, y1)) = (layout.at(*u), layout.at(*v));
            let _ = write!(
                out,
                "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{red}\" stroke-width=\"{}\" stroke-linecap=\"round\"/>",
                num(x0),
                num(y0),
                num(x1),
                num(y1),
                num(layout.px(4.0, 0.25))
            );
            ((x0 + x1) / 2.0, (y0 + y1) / 2.0)
        }
        [] => (0.0, 0.0),
    };
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"{}\" font-size=\"{}\" fill=\"{red}\" font-weight=\"bold\">{}</text></g>",
        num(x),
        num(y),
        num(font),
        c.time
    );
}

/// Writes a circle at `centre` with `paint` attributes and `inner` content.
fn circle(out: &mut String, (x, y): (f64, f64), r: f64, paint: &str, inner: &str) {
    let _ =
        write!(out, "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" {paint}>{inner}</circle>", num(x), num(y), num(r));
}

/// Returns the times at which an agent's motion changes (it turns, stops or sets off),
/// with its position then: the first at t=0, the last at its arrival. Between two of them
/// it moves in a straight line at one cell per step, or waits.
fn corners(path: &[Vertex], layout: &Layout) -> Vec<(usize, (f64, f64))> {
    let at: Vec<(f64, f64)> = path.iter().map(|&v| layout.at(v)).collect();
    let step = |t: usize| match (at.get(t), at.get(t + 1)) {
        (Some(&(x0, y0)), Some(&(x1, y1))) => Some((x1 - x0, y1 - y0)),
        _ => None,
    };
    let mut out = Vec::new();
    for (t, &p) in at.iter().enumerate() {
        let turns = t == 0 || t + 1 == at.len() || step(t - 1) != step(t);
        if turns {
            out.push((t, p));
        }
    }
    out
}

/// Escapes text for SVG content.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Returns `svg` rasterised as a PNG at its own size, text in the system's fonts.
///
/// # Errors
/// [`RenderError::Png`] if resvg cannot parse the SVG or make the image.
#[cfg(feature = "png")]
pub fn png(svg: &str) -> Result<Vec<u8>, RenderError> {
    use resvg::{tiny_skia, usvg};
    let mut options = usvg::Options::default();
    options.fontdb_mut().load_system_fonts();
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| RenderError::Png(e.to_string()))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| RenderError::Png(format!("no {}x{} image", size.width(), size.height())))?;
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| RenderError::Png(e.to_string()))
}
