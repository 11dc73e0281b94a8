//! `mapf-render`: its flags and the pictures written.

use crate::args::{InstanceArgs, ModelArgs, OutputArgs, PlanFileArgs};
use crate::error::{Error, Result};
use clap::Parser;
use mapf_sat::exit;
use mapf_sat::output::{self, Output};
use mapf_sat::render::{self, View};
use mapf_sat::validate;
use std::path::PathBuf;

/// Draw a MAPF plan on its map or graph as an SVG picture (or a PNG).
///
/// The grid with its blocked cells (or the graph's vertices, on a circle, and edges), each
/// agent in its own colour (20 distinct, then again) with its path, start (hollow square)
/// and goal (filled square); hovering an agent shows its number and cost. A caption names
/// the instance and gives the sum of costs, makespan and lower bound. A plan that
/// mapf-validate rejects is drawn too, with each collision's cell and time in red. --time T
/// draws the positions at time T; --animate moves the agents step by step, looping, with
/// a time counter (SMIL: any browser, no script).
///
/// The SVG goes to -o FILE, or to stdout unless --png is given. The plan may be in any
/// format mapf-validate reads (docs/plan.md).
///
/// Exit codes: 0 drawn (an invalid plan too: a note on stderr names its first violation),
/// 2 usage, input or I/O error (no output file is left; -o and --png are both written or
/// neither), 129/130/143 interrupted by SIGHUP/SIGINT/SIGTERM.
#[derive(Parser, Debug)]
#[command(name = "mapf-render", version, about, long_about, max_term_width = 100)]
pub struct Args {
    #[command(flatten)]
    instance: InstanceArgs,
    #[command(flatten)]
    model: ModelArgs,
    /// Animate the plan: the agents move one cell per step and a time counter counts up,
    /// resting at the starts and at the goals, looping.
    #[arg(long, conflicts_with = "time")]
    animate: bool,
    /// With --animate: seconds per time step.
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "SECS",
        default_value_t = 0.5,
        requires = "animate"
    )]
    step_seconds: f64,
    /// Draw the positions at time T only (after its arrival an agent stays at its goal).
    #[arg(allow_negative_numbers = true, long, value_name = "T")]
    time: Option<usize>,
    /// Also write the picture as a PNG, rasterised by resvg (an animation: its first frame).
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
    #[command(flatten)]
    output: OutputArgs,
    #[command(flatten)]
    plan: PlanFileArgs,
}

/// Runs `mapf-render`; returns the exit code.
///
/// # Errors
/// Whatever stopped it ([`Error`]); no picture is written then.
pub fn run(args: &Args) -> Result<u8> {
    let view = match (args.animate, args.time) {
        (true, _) if !(args.step_seconds.is_finite() && args.step_seconds > 0.0) => {
            return Err(Error::Usage(format!(
                "--step-seconds must be a positive number, not {}",
                args.step_seconds
            )))
        }
        (true, _) => View::Animate { step: args.step_seconds },
        (false, Some(t)) => View::At(t),
        (false, None) => View::Plan,
    };
    let instance = args.instance.load()?;
    let mut inputs = instance.files();
    inputs.push(&args.plan.plan);
    // Both files are checked (and told apart) before anything is drawn.
    let mut files = Vec::new();
    if let Some(png) = &args.png {
        files.push(("--png", png.as_path()));
    }
    let svg_to_file = args.output.output.as_deref().filter(|p| p.as_os_str() != "-");
    if let Some(svg) = svg_to_file {
        files.push(("-o", svg));
    }
    let mut opened = Output::open_all(&files, &inputs)?.into_iter();
    let png_output = args.png.as_ref().and_then(|_| opened.next());
    let svg_output = match (svg_to_file, &args.png) {
        (Some(_), _) => opened.next(),
        (None, Some(_)) if args.output.output.is_none() => None,
        (None, _) => Some(Output::open(None, &[])?),
    };
    let (instance, contents) = args.plan.load_with(&args.instance)?;
    for note in &contents.notes {
        crate::diag!("mapf-render: note: {note}");
    }
    let file = contents.only()?;
    let model = args.model.model;
    let conflicts = validate::collisions::conflicts(&instance, &file, model);
    if let Err(violation) = validate::check_file(&instance, &file, model) {
        crate::diag!(
            "mapf-render: note: the plan is invalid: {violation}; {} collision(s) marked in red",
            conflicts.len()
        );
    }
    let svg = render::svg(&instance, &file, &conflicts, view)?;
    // Everything is made before anything is written, and both files or neither.
    let png = args.png.as_ref().map(|_| render::png(&svg)).transpose()?;
    let mut outputs = Vec::new();
    if let (Some(output), Some(png)) = (png_output, &png) {
        outputs.push((output, png.as_slice()));
    }
    if let Some(output) = svg_output {
        outputs.push((output, svg.as_bytes()));
    }
    output::write_all(outputs)?;
    Ok(exit::OK)
}
