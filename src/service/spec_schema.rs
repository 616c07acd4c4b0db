//! The schema of a spec in the contract, one object per scene: as a request takes it
//! ([`Spec`]: the common parts' fields optional) and as the store holds and answers it
//! ([`StoredSpec`]: normalised, every part and field present).

use utoipa::openapi::schema::{AdditionalProperties, ObjectBuilder, OneOfBuilder, Schema, Type};
use utoipa::openapi::{Ref, RefOr};
use utoipa::{PartialSchema, ToSchema};

use crate::scene::{channel, collapse, creep, oscillatory_shear, pipe, slab, steady_shear, stress_relaxation};
use crate::spec::{Fluid, LatticeSpec, RunSpec, Spec};

/// Collects `T`'s schema and those it names into `schemas` and gives a reference to it.
type Part = fn(&mut Vec<(String, RefOr<Schema>)>) -> Ref;

fn part<T: ToSchema>(schemas: &mut Vec<(String, RefOr<Schema>)>) -> Ref {
    schemas.push((T::name().into(), T::schema()));
    T::schemas(schemas);
    Ref::from_schema_name(T::name())
}

/// `T`'s schema as a request takes it (its name with `Request` after it): every field may be
/// left out or null (then it takes its default), and no other field is allowed, as the
/// spec's parser reads it.
fn request_part<T: ToSchema>(schemas: &mut Vec<(String, RefOr<Schema>)>) -> Ref {
    part::<T>(schemas);
    let name = format!("{}Request", T::name());
    let mut schema = serde_json::to_value(T::schema()).expect("a schema serialises");
    let object = schema.as_object_mut().expect("a spec part is an object");
    object.remove("required");
    object.insert("additionalProperties".into(), false.into());
    let described = object.get("description").and_then(|d| d.as_str()).unwrap_or("").to_string();
    object.insert(
        "description".into(),
        format!("{described} Any field may be left out or null: then it takes its default.").trim_start().into(),
    );
    for property in
        object.get_mut("properties").and_then(|p| p.as_object_mut()).into_iter().flat_map(|p| p.values_mut())
    {
        *property = nullable(std::mem::take(property));
    }
    schemas.push((name.clone(), serde_json::from_value(schema).expect("the request schema reads back")));
    Ref::from_schema_name(name)
}

/// `schema`, also allowing null.
fn nullable(mut schema: serde_json::Value) -> serde_json::Value {
    use serde_json::{json, Value};
    match schema.get_mut("type") {
        Some(Value::String(t)) if t != "null" => {
            let t = t.clone();
            schema["type"] = json!([t, "null"]);
            schema
        }
        Some(Value::Array(types)) => {
            if !types.contains(&json!("null")) {
                types.push(json!("null"));
            }
            schema
        }
        _ => {
            let description = schema.as_object_mut().and_then(|o| o.remove("description"));
            let mut either = json!({"oneOf": [schema, {"type": "null"}]});
            if let Some(d) = description {
                either["description"] = d;
            }
            either
        }
    }
}

/// Each scene's name with its geometry and drive.
const SCENE_PARTS: [(&str, Part, Part); 7] = [
    ("oscillatory_shear", part::<slab::Plates>, part::<oscillatory_shear::Drive>),
    ("pipe", part::<pipe::Geometry>, part::<pipe::Drive>),
    ("collapse", part::<collapse::Geometry>, part::<collapse::Drive>),
    ("channel", part::<slab::Plates>, part::<channel::Drive>),
    ("steady_shear", part::<slab::Plates>, part::<steady_shear::Drive>),
    ("stress_relaxation", part::<slab::Plates>, part::<stress_relaxation::Drive>),
    ("creep", part::<slab::Plates>, part::<creep::Drive>),
];

/// A spec's schema, one object per scene, its `scene` naming it: as a request takes it
/// (`stored` false: only `scene`, `geometry` and `drive` required, the common parts' fields
/// optional) or as the store holds it, normalised (`stored`: every part and field). The
/// schemas it names go to `schemas`.
fn spec_schema(schemas: &mut Vec<(String, RefOr<Schema>)>, stored: bool) -> Schema {
    let mut one_of = OneOfBuilder::new().description(Some(if stored {
        "An experiment as stored: the scene and its parts, normalised, every default filled in."
    } else {
        "An experiment: the scene and its parts. Every part but `geometry` and `drive` may be \
         left out, and so may any field with a default (its description names it); no other \
         field is allowed."
    }));
    let common: [(&str, Part); 3] = if stored {
        [("fluid", part::<Fluid>), ("lattice", part::<LatticeSpec>), ("run", part::<RunSpec>)]
    } else {
        [("fluid", request_part::<Fluid>), ("lattice", request_part::<LatticeSpec>), ("run", request_part::<RunSpec>)]
    };
    for (name, geometry, drive) in SCENE_PARTS {
        let mut scene = ObjectBuilder::new()
            .property("scene", ObjectBuilder::new().schema_type(Type::String).enum_values(Some([name])))
            .required("scene")
            .property("geometry", geometry(schemas))
            .required("geometry")
            .property("drive", drive(schemas))
            .required("drive")
            .additional_properties(Some(AdditionalProperties::FreeForm(false)));
        for (key, schema) in common {
            scene = scene.property(key, schema(schemas));
            if stored {
                scene = scene.required(key);
            }
        }
        one_of = one_of.item(scene);
    }
    one_of.into()
}

impl PartialSchema for Spec {
    fn schema() -> RefOr<Schema> {
        spec_schema(&mut Vec::new(), false).into()
    }
}

impl ToSchema for Spec {
    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        spec_schema(schemas, false);
    }
}

/// The schema of a spec as the store holds and answers it (`StoredSpec`): normalised, every
/// part and field present.
pub struct StoredSpec;

impl PartialSchema for StoredSpec {
    fn schema() -> RefOr<Schema> {
        spec_schema(&mut Vec::new(), true).into()
    }
}

impl ToSchema for StoredSpec {
    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        spec_schema(schemas, true);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spec_schema_has_every_scene_of_the_registry() {
        let names: Vec<&str> = SCENE_PARTS.iter().map(|p| p.0).collect();
        let registry: Vec<&str> = crate::scene::SCENES.iter().map(|e| e.name).collect();
        assert_eq!(names, registry);
    }
}
