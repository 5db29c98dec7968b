//! The world as the twin simulates it: the [`World`] a service may know,
//! and the truth only the simulator and the evaluation read — the magnetic
//! field everywhere in it.

use std::ops::Deref;
use std::path::Path;

use nalgebra::{Vector2, Vector3};

use crate::base::error::Result;
use crate::sim::field::MagneticField;
use crate::sim::field::spec::FieldSpec;
use crate::world::World;
use crate::world::file;

/// A world with its true magnetic field.
#[derive(Debug, Clone)]
pub struct TrueWorld {
    /// What a service may know of it.
    pub world: World,
    /// The magnetic field the twin simulates everywhere in the world: the
    /// file's `[field]`, or the Earth's alone when it has none.
    pub field: MagneticField,
    /// Whether the file gave the field (`[field]`): only then is `field`
    /// the world's true field, to score maps and field goals against. A
    /// real building's world has none.
    pub field_known: bool,
}

impl From<World> for TrueWorld {
    /// `world` with the Earth's field alone, not known to be its truth.
    fn from(world: World) -> TrueWorld {
        TrueWorld {
            world,
            field: MagneticField::default(),
            field_known: false,
        }
    }
}

impl Deref for TrueWorld {
    type Target = World;

    fn deref(&self) -> &World {
        &self.world
    }
}

impl TrueWorld {
    /// Loads a world file (`.toml`) or a map_server map (`.yaml`) with its
    /// field; see [`file::load`].
    pub fn load(path: &Path) -> Result<TrueWorld> {
        let (world, spec) = file::load_with::<FieldSpec>(path)?;
        TrueWorld::with_spec(world, spec.as_ref(), path)
    }

    /// Parses a TOML world with its field; `path` names it in errors.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<TrueWorld> {
        let (world, spec) = file::from_toml_str_with::<FieldSpec>(text, path)?;
        TrueWorld::with_spec(world, spec.as_ref(), path)
    }

    fn with_spec(world: World, spec: Option<&FieldSpec>, path: &Path) -> Result<TrueWorld> {
        let field = spec
            .map(|f| MagneticField::from_spec(f, path, &world.bounds))
            .transpose()?;
        Ok(TrueWorld {
            world,
            field_known: field.is_some(),
            field: field.unwrap_or_default(),
        })
    }

    /// The world's true field, when its file gives one.
    pub fn true_field(&self) -> Option<&MagneticField> {
        self.field_known.then_some(&self.field)
    }

    /// The simulated field at `points` at `height`, µT, map frame.
    pub fn field_at(&self, points: &[Vector2<f64>], height: f64) -> Vec<Vector3<f64>> {
        points
            .iter()
            .map(|p| self.field.at(Vector3::new(p.x, p.y, height)) * 1e6)
            .collect()
    }
}
