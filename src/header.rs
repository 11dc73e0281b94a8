//! The comment lines at the top of every formula mapf-sat writes: who wrote it, for
//! which instance and parameters, the size of each clause family, and the variable map
//! back to (agent, vertex, time) that lets `mapf-decode` work from the CNF alone.
//!
//! Line by line (each behind `c `, all before the p-line):
//! ```text
//! mapf-sat 0.1.0 mapf-encode
//! command mapf-encode --scen s.scen --agents 3 --delta 1
//! instance fingerprint 9f0c2d3e4a5b6c7d vertices 64 edges 112 agents 3
//! instance map PATH | instance scen PATH | instance graph PATH
//! param NAME VALUE            (model, algorithm, mu, delta, delta_prime, xi0, mu0, cardinality, amo)
//! family NAME vars V clauses C
//! agent A start V goal V xi0 D window L
//! layer A T FIRST_VAR V1 V2 ...  (node j of agent A at time T is FIRST_VAR + j, at vertex Vj)
//! ```
//! Vertices are graph vertex ids; on grids the instance maps them to cells.

use crate::distances::Distances;
use crate::encode::Encoding;
use crate::instance::{Instance, Origin};

/// The generator line's first words.
pub const GENERATOR: &str = concat!("mapf-sat ", env!("CARGO_PKG_VERSION"));

/// Returns the header comment lines (without the `c ` prefix) of `enc`.
///
/// `program` names the binary and `args` its full command line.
#[must_use]
pub fn comments(
    program: &str,
    args: &[String],
    instance: &Instance,
    dist: &Distances,
    enc: &Encoding,
) -> Vec<String> {
    let p = &enc.params;
    let mut out = Vec::with_capacity(16 + enc.mdds.len() * (p.mu as usize + 2));
    out.push(format!("{GENERATOR} {program}"));
    out.push(format!("command {}", args.iter().map(|a| shell_quote(a)).collect::<Vec<_>>().join(" ")));
    out.push(format!(
        "instance fingerprint {} vertices {} edges {} agents {}",
        instance.fingerprint(),
        instance.graph.num_vertices(),
        instance.graph.num_edges(),
        instance.agents.len()
    ));
    match &instance.origin {
        Origin::MovingAi { map, scen } => {
            out.push(format!("instance map {}", map.display()));
            out.push(format!("instance scen {}", scen.display()));
        }
        Origin::Json { path } => out.push(format!("instance graph {}", path.display())),
        Origin::Memory => {}
    }
    let dp = p.delta_prime.map_or("none".to_owned(), |k| k.to_string());
    let card = if enc.bounded { p.cardinality.name() } else { "none" };
    for (name, value) in [
        ("model", p.model.name().to_owned()),
        ("algorithm", p.algorithm.name().to_owned()),
        ("mu", p.mu.to_string()),
        ("delta", p.delta.to_string()),
        ("delta_prime", dp),
        ("xi0", dist.xi0().to_string()),
        ("mu0", dist.mu0().to_string()),
        ("cardinality", card.to_owned()),
        ("amo", p.amo.name().to_owned()),
        ("one_position", if p.one_position { "yes" } else { "no" }.to_owned()),
    ] {
        out.push(format!("param {name} {value}"));
    }
    for s in &enc.stats {
        out.push(format!("family {} vars {} clauses {}", s.family.name(), s.vars, s.clauses));
    }
    for (a, (agent, mdd)) in instance.agents.iter().zip(&enc.mdds).enumerate() {
        out.push(format!(
            "agent {a} start {} goal {} xi0 {} window {}",
            agent.start,
            agent.goal,
            dist.xi0_of(a),
            mdd.window()
        ));
    }
    let mut line = String::new();
    for (a, mdd) in enc.mdds.iter().enumerate() {
        for t in 0..mdd.num_layers() {
            line.clear();
            line.push_str(&format!("layer {a} {t} {}", enc.first_var[a][t]));
            for v in mdd.layer(t) {
                line.push(' ');
                line.push_str(itoa::Buffer::new().format(*v));
            }
            out.push(line.clone());
        }
    }
    out
}

/// Returns the value of the `param NAME VALUE` line among header `comments` (lines
/// without the `c `, as [`comments`] returns them).
#[must_use]
pub fn param<'a>(comments: &'a [String], name: &str) -> Option<&'a str> {
    comments.iter().find_map(|c| c.strip_prefix("param ")?.strip_prefix(name)?.strip_prefix(' '))
}

/// Quotes an argument for a POSIX shell when it needs it.
fn shell_quote(arg: &str) -> String {
    if !arg.is_empty() && arg.bytes().all(|b| b.is_ascii_alphanumeric() || b"-_./=:,+@%".contains(&b)) {
        arg.to_owned()
    } else {
        format!("'{}'", arg.replace('\'', r"'\''"))
    }
}

/// What `mapf-decode` needs from a formula's header comments.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Header {
    /// The instance fingerprint.
    pub fingerprint: String,
    /// Number of agents.
    pub agents: usize,
    /// `instance map` path, if any.
    pub map: Option<String>,
    /// `instance scen` path, if any.
    pub scen: Option<String>,
    /// `instance graph` path, if any.
    pub graph: Option<String>,
    /// `param` lines, in order.
    pub params: Vec<(String, String)>,
    /// The variable map of the `layer` lines.
    pub var_map: crate::decode::VarMap,
    /// Variables and clauses of the `family` lines, summed.
    pub family_totals: (u64, u64),
    /// The line of each `layer` line: `layer_lines[a][t]`, as `var_map.layers[a][t]`.
    pub layer_lines: Vec<Vec<usize>>,
}

impl Header {
    /// Checks the variable map against the instance it is for: every layer's vertices
    /// are the graph's, every agent the header counts has layers, one per time `0..=mu`.
    ///
    /// # Errors
    /// An [`InputError`](crate::instance::InputError) at the first layer line that
    /// breaks this (a header edited by hand, or for another graph).
    pub fn check(&self, path: &str, num_vertices: usize) -> Result<(), crate::instance::InputError> {
        use crate::instance::{InputError, InputErrorKind};
        let mu = self.param("mu").and_then(|m| m.parse::<usize>().ok());
        // Every agent the header counts has layer lines: one without is a cut header,
        // not an agent the model lost.
        let first = self.layer_lines.iter().flatten().min().copied().unwrap_or(1);
        if let Some(a) = (0..self.agents).find(|&a| self.var_map.layers.get(a).map_or(true, Vec::is_empty)) {
            let line = self.layer_lines.iter().skip(a).flatten().next().copied().unwrap_or(first);
            return Err(InputError::at(
                path,
                line,
                InputErrorKind::Message(format!(
                    "the header counts {} agents, but agent {a} has no layer lines: the header is cut or edited",
                    self.agents
                )),
            ));
        }
        for (a, layers) in self.var_map.layers.iter().enumerate() {
            for (t, (_, vs)) in layers.iter().enumerate() {
                if let Some(v) = vs.iter().find(|&&v| v as usize >= num_vertices) {
                    return Err(InputError::at(
                        path,
                        self.layer_lines.get(a).and_then(|l| l.get(t)).copied().unwrap_or(0),
                        InputErrorKind::Message(format!(
                            "layer {t} of agent {a} names vertex {v}, but the instance has {num_vertices} vertices"
                        )),
                    ));
                }
            }
            if let Some(mu) = mu.filter(|&mu| !layers.is_empty() && layers.len() != mu.saturating_add(1)) {
                let line = self.layer_lines.get(a).and_then(|l| l.last()).copied().unwrap_or(0);
                return Err(InputError::at(
                    path,
                    line,
                    InputErrorKind::Message(format!(
                        "agent {a} has layers 0..={}, but param mu is {mu}: layer lines are missing",
                        layers.len() - 1
                    )),
                ));
            }
        }
        Ok(())
    }

    /// Returns the value of `param NAME`.
    #[must_use]
    pub fn param(&self, name: &str) -> Option<&str> {
        self.params.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_str())
    }
}

/// Reads the header comments of a formula written by mapf-sat (the lines before the
/// p-line); `path` names the file in errors.
///
/// # Errors
/// An [`InputError`](crate::instance::InputError) at the first line that breaks the format (agent lines out of order
/// or not as many as the count, a layer before its agent line, a layer whose variables
/// reach `i32::MAX`), or when the file was not written by mapf-sat (no generator line, no
/// fingerprint, no layers).
pub fn parse(text: &str, path: &str) -> Result<Header, crate::instance::InputError> {
    use crate::instance::{expected, InputError, InputErrorKind};
    let mut h = Header::default();
    let mut generator = false;
    // The `agent` lines seen, and the line of the count they must match: every agent
    // has one, so what the count allocates is bounded by the text.
    let mut agent_lines = 0usize;
    let mut count_line = 0usize;
    let err = |no: usize, what: &str, line: &str| InputError::at(path, no, expected(what, line));
    for (i, raw) in text.lines().enumerate() {
        let no = i + 1;
        let line = raw.strip_suffix('\r').unwrap_or(raw);
        if line.starts_with('p') {
            break;
        }
        let Some(body) = line.strip_prefix("c ") else {
            if line == "c" || line.is_empty() {
                continue;
            }
            return Err(err(no, "a comment line `c ...` before the p-line", line));
        };
        let words: Vec<&str> = body.split(' ').collect();
        match words.as_slice() {
            ["mapf-sat", ..] => generator = true,
            ["instance", "fingerprint", fp, "vertices", _, "edges", _, "agents", k] => {
                h.fingerprint = (*fp).to_owned();
                h.agents = k.parse().map_err(|_| err(no, "an agent count", k))?;
                count_line = no;
            }
            ["instance", kind @ ("map" | "scen" | "graph"), ..] => {
                // The path is the rest of the line after `instance KIND `, spaces and all.
                let value = body.get("instance ".len() + kind.len() + 1..).unwrap_or("");
                if value.is_empty() {
                    return Err(err(no, &format!("a path after `instance {kind}`"), body));
                }
                let slot = match *kind {
                    "map" => &mut h.map,
                    "scen" => &mut h.scen,
                    _ => &mut h.graph,
                };
                *slot = Some(value.to_owned());
            }
            ["param", name, value] => h.params.push(((*name).to_owned(), (*value).to_owned())),
            ["family", _, "vars", v, "clauses", c] => {
                let num = |s: &str| s.parse::<u64>().map_err(|_| err(no, "a count in the family line", s));
                h.family_totals.0 = h.family_totals.0.saturating_add(num(v)?);
                h.family_totals.1 = h.family_totals.1.saturating_add(num(c)?);
            }
            ["agent", a, ..] => {
                if a.parse::<usize>().ok() != Some(agent_lines) {
                    return Err(err(no, &format!("`agent {agent_lines} ...` (agent lines in order)"), body));
                }
                agent_lines += 1;
            }
            ["layer", a, t, first, vertices @ ..] => {
                let num = |s: &str| s.parse::<u32>().map_err(|_| err(no, "a number in the layer line", s));
                let (a, t, first) = (num(a)? as usize, num(t)? as usize, num(first)?);
                let vs = vertices.iter().map(|v| num(v)).collect::<Result<Vec<_>, _>>()?;
                if a + 1 < h.var_map.layers.len() || a >= h.agents {
                    let want = format!(
                        "layers of agent {} or later, below {}",
                        h.var_map.layers.len().saturating_sub(1),
                        h.agents
                    );
                    return Err(err(no, &want, body));
                }
                if a >= agent_lines {
                    return Err(err(no, &format!("the `agent {a}` line before its layers"), body));
                }
                // An agent without layer lines has an emptied MDD (the formula is UNSAT).
                while h.var_map.layers.len() <= a {
                    h.var_map.layers.push(Vec::new());
                    h.layer_lines.push(Vec::new());
                }
                let layers = &mut h.var_map.layers[a];
                if t != layers.len() || first == 0 || i32::try_from(first).is_err() {
                    return Err(err(
                        no,
                        &format!("layer {} of agent {a} with a positive first variable", layers.len()),
                        body,
                    ));
                }
                // Node j is variable first + j; first + len must fit too, as users of the
                // map (`VarMap::max_var`) compute it.
                if i32::try_from(u64::from(first) + vs.len() as u64).is_err() {
                    return Err(err(no, "a layer whose variables stay below 2147483647", body));
                }
                layers.push((first as i32, vs));
                if let Some(lines) = h.layer_lines.get_mut(a) {
                    lines.push(no);
                }
            }
            _ => {}
        }
    }
    if !generator || h.fingerprint.is_empty() {
        return Err(InputError::file(
            path,
            InputErrorKind::Message(
                "not a formula written by mapf-sat (no `c mapf-sat` generator or fingerprint line before the p-line)"
                    .into(),
            ),
        ));
    }
    if agent_lines != h.agents {
        return Err(InputError::at(
            path,
            count_line,
            InputErrorKind::Expected {
                expected: format!("one `agent` line for each of the {} agents", h.agents),
                found: format!("{agent_lines} agent line{}", if agent_lines == 1 { "" } else { "s" }),
            },
        ));
    }
    h.var_map.layers.resize(h.agents, Vec::new());
    h.layer_lines.resize(h.agents, Vec::new());
    Ok(h)
}
