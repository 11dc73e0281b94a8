//! Conflict models: which joint moves of two agents collide.

/// The collision rules a plan must respect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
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

crate::names::named!(Model, "model", [
    Model::Standard => "standard",
        "Vertex and swap conflicts forbidden; following and rotations allowed (the MovingAI / MAPF Tracker benchmark model)",
    Model::Pebble => "pebble",
        "Vertex conflicts and following forbidden: an agent may only enter a vertex that was empty at the previous step (Surynek's original MDD-SAT model). This also forbids swaps and rotations",
]);
