//! Writers for the library's input formats: JSON, and MovingAI map and scen.

use super::tiny::Tiny;

/// The instance in the library's JSON format:
/// `{"vertices":N,"edges":[[u,v],...],"agents":[{"start":s,"goal":g},...]}`.
pub fn to_json(t: &Tiny) -> String {
    let edges: Vec<String> = t.edges.iter().map(|(u, v)| format!("[{u},{v}]")).collect();
    let agents: Vec<String> =
        t.starts.iter().zip(&t.goals).map(|(s, g)| format!("{{\"start\":{s},\"goal\":{g}}}")).collect();
    format!("{{\"vertices\":{},\"edges\":[{}],\"agents\":[{}]}}", t.n, edges.join(","), agents.join(","))
}

/// For grid instances, the MovingAI `.map` text and a `.scen` text (naming the map
/// `tiny.map`) with one row per agent; `None` for graph instances.
pub fn to_movingai(t: &Tiny) -> Option<(String, String)> {
    let (width, height, passable) = t.grid.as_ref()?;
    let mut map = format!("type octile\nheight {height}\nwidth {width}\nmap\n");
    for row in passable.chunks(*width) {
        map.extend(row.iter().map(|&p| if p { '.' } else { '@' }));
        map.push('\n');
    }
    let mut scen = String::from("version 1\n");
    for (&s, &g) in t.starts.iter().zip(&t.goals) {
        let ((sx, sy), (gx, gy)) = (t.cell_of(s)?, t.cell_of(g)?);
        scen.push_str(&format!("0\ttiny.map\t{width}\t{height}\t{sx}\t{sy}\t{gx}\t{gy}\t0\n"));
    }
    Some((map, scen))
}
