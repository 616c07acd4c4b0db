//! The schema of a spec in the contract, one object per scene: as a request takes it
//! ([`Spec`]: the common parts' fields optional) and as the store holds and answers it
//! ([`StoredSpec`]: normalised, every part and field present).

use utoipa::openapi::schema::{AdditionalProperties, ObjectBuilder, OneOfBuilder, Schema, Type};
use utoipa::openapi::{Ref, RefOr};
use utoipa::{PartialSchema, ToSchema};

use crate::scene::{part_schema, SCENES};
use crate::spec::{Fluid, LatticeSpec, RunSpec, Spec};

/// Collects a part's schema and those it names into the list and gives a reference to it.
type Part = crate::scene::PartSchema;

/// `T`'s schema as a request takes it (its name with `Request` after it): every field may be
/// left out or null (then it takes its default), and no other field is allowed, as the
/// spec's parser reads it.
fn request_part<T: ToSchema>(schemas: &mut Vec<(String, RefOr<Schema>)>) -> Ref {
    part_schema::<T>(schemas);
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
        [("fluid", part_schema::<Fluid>), ("lattice", part_schema::<LatticeSpec>), ("run", part_schema::<RunSpec>)]
    } else {
        [("fluid", request_part::<Fluid>), ("lattice", request_part::<LatticeSpec>), ("run", request_part::<RunSpec>)]
    };
    for entry in SCENES {
        let mut scene = ObjectBuilder::new()
            .property("scene", ObjectBuilder::new().schema_type(Type::String).enum_values(Some([entry.name])))
            .required("scene")
            .property("geometry", (entry.geometry)(schemas))
            .required("geometry")
            .property("drive", (entry.drive)(schemas))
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
