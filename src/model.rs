//! Conflict models: which joint moves of two agents collide.

/// The collision rules a plan must respect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, clap::ValueEnum)]
pub enum Model {
    /// Vertex and swap conflicts forbidden; following and rotations allowed (the
    /// MovingAI / MAPF Tracker benchmark model).
    #[default]
    Standard,
    /// Vertex conflicts and following forbidden: an agent may only enter a vertex that
    /// was empty at the previous step (Surynek's original MDD-SAT model). This also
    /// forbids swaps and rotations.
    Pebble,
}

impl Model {
    /// Returns the model's name as used on the command line and in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Model::Standard => "standard",
            Model::Pebble => "pebble",
        }
    }

    /// Parses a model name as written by [`Model::name`].
    #[must_use]
    pub fn from_name(name: &str) -> Option<Model> {
        match name {
            "standard" => Some(Model::Standard),
            "pebble" => Some(Model::Pebble),
            _ => None,
        }
    }
}
