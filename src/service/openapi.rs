//! The service's contract: an OpenAPI 3.1 document built from the Rust types of the requests
//! and answers (utoipa), served at `GET /api/v1/openapi.json`. Every operation may also answer
//! an error as `application/problem+json` (the `4XX` and `5XX` responses, schema `Problem`).

use axum::Json;
use utoipa::openapi::schema::{AdditionalProperties, ObjectBuilder, OneOfBuilder, Schema, Type};
use utoipa::openapi::{ContentBuilder, OpenApi as Document, Ref, RefOr, ResponseBuilder};
use utoipa::{Modify, OpenApi, PartialSchema, ToSchema};

use super::{calibrations, datasets, experiments, fits, flow_curve, paper, plots, problem, results, runs, sweeps};
use crate::scene::{channel, collapse, creep, oscillatory_shear, pipe, slab, steady_shear, stress_relaxation};
use crate::spec::{Fluid, LatticeSpec, RunSpec, Spec};

#[derive(OpenApi)]
#[openapi(
    info(title = "rheolab", description = "A virtual rheometer's REST service. SI units throughout; each field's description names its unit."),
    paths(
        runs::health,
        document,
        experiments::submit,
        experiments::check,
        sweeps::submit,
        sweeps::list,
        sweeps::show,
        sweeps::cancel,
        results::sweep_moduli,
        flow_curve::flow_curve,
        sweeps::phase_map,
        fits::sweep_fit,
        datasets::create,
        datasets::list,
        datasets::show,
        calibrations::submit,
        calibrations::list,
        calibrations::show,
        calibrations::cancel,
        runs::list,
        runs::show,
        runs::cancel,
        results::run_moduli,
        results::profile,
        results::energy,
        plots::run_names,
        plots::run_plot,
        plots::sweep_plot,
        runs::events,
        paper::cases,
    ),
    components(schemas(problem::Body, Spec, StoredSpec)),
    modifiers(&ProblemAnswers, &SceneNames)
)]
struct Contract;

/// The contract as JSON.
pub fn document_json() -> serde_json::Value {
    let mut doc = serde_json::to_value(Contract::openapi()).expect("the contract serialises");
    if let Some(schemas) = doc.pointer_mut("/components/schemas").and_then(serde_json::Value::as_object_mut) {
        non_finite_numbers(schemas);
    }
    doc
}

/// The contract as pretty-printed JSON text, as `rheolab openapi` prints it and
/// `api/openapi.json` holds it.
pub fn document_text() -> String {
    serde_json::to_string_pretty(&document_json()).expect("the contract serialises")
}

/// This document.
#[utoipa::path(get, path = "/api/v1/openapi.json", tag = "service",
    responses((status = 200, description = "The OpenAPI 3.1 document of this service", body = Object)))]
pub async fn document() -> Json<serde_json::Value> {
    Json(document_json())
}

/// Adds the problem+json error answers to every operation.
struct ProblemAnswers;

impl Modify for ProblemAnswers {
    fn modify(&self, openapi: &mut Document) {
        for item in openapi.paths.paths.values_mut() {
            for operation in [&mut item.get, &mut item.post].into_iter().flatten() {
                for (range, description) in [
                    (
                        "4XX",
                        "The request is refused: a bad spec or query names the field, the value and what is allowed",
                    ),
                    ("5XX", "The server failed (its log has the cause under `instance`) or the database is busy"),
                ] {
                    let content = ContentBuilder::new().schema(Some(Ref::from_schema_name("Problem"))).build();
                    let answer =
                        ResponseBuilder::new().description(description).content("application/problem+json", content);
                    operation.responses.responses.entry(range.into()).or_insert_with(|| answer.build().into());
                }
            }
        }
    }
}

/// Names each scene of the report's `SceneResult` as the registry and serde do: the derive
/// cannot read the names the `scenes!` macro hands serde, and writes the variants' names.
struct SceneNames;

impl Modify for SceneNames {
    fn modify(&self, openapi: &mut Document) {
        let Some(RefOr::T(Schema::OneOf(results))) =
            openapi.components.as_mut().and_then(|c| c.schemas.get_mut(crate::scene::Result::name().as_ref()))
        else {
            panic!("the report's SceneResult is a oneOf, one item per scene");
        };
        assert_eq!(results.items.len(), crate::scene::SCENES.len(), "SceneResult has one item per scene");
        for (item, entry) in results.items.iter_mut().zip(crate::scene::SCENES) {
            let RefOr::T(Schema::Object(object)) = item else { panic!("a SceneResult item is an object") };
            let name = ObjectBuilder::new().schema_type(Type::String).enum_values(Some([entry.name]));
            object.properties.insert("scene".into(), name.into());
        }
    }
}

/// Lets every floating-point number of an answer be null in the `schemas` of the document:
/// serde_json writes a non-finite one (NaN where nothing was measured, ±∞) as null. The
/// schemas a request names are left as they are: the parser refuses null where it takes no
/// default.
fn non_finite_numbers(schemas: &mut serde_json::Map<String, serde_json::Value>) {
    use serde_json::Value;
    // The schemas a request names, by following references from the request bodies.
    let mut requested: Vec<String> = vec![Spec::name().into(), crate::sweep::RawSweep::name().into()];
    let mut k = 0;
    while k < requested.len() {
        let text = schemas.get(&requested[k]).map(Value::to_string).unwrap_or_default();
        for (at, _) in text.match_indices("#/components/schemas/") {
            let name: String = text[at + 21..].chars().take_while(|c| *c != '"').collect();
            if !requested.contains(&name) {
                requested.push(name);
            }
        }
        k += 1;
    }
    fn widen(node: &mut Value) {
        match node {
            Value::Object(object) => {
                if object.get("format").and_then(Value::as_str) == Some("double")
                    && object.get("type").and_then(Value::as_str) == Some("number")
                {
                    object.insert("type".into(), serde_json::json!(["number", "null"]));
                }
                object.values_mut().for_each(widen);
            }
            Value::Array(items) => items.iter_mut().for_each(widen),
            _ => {}
        }
    }
    for (name, schema) in schemas.iter_mut() {
        if !requested.contains(name) {
            widen(schema);
        }
    }
}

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

    #[test]
    fn every_schema_the_contract_names_is_in_it() {
        let doc = document_json();
        let text = doc.to_string();
        let schemas = doc["components"]["schemas"].as_object().unwrap();
        for (k, _) in text.match_indices("#/components/schemas/") {
            let name: String = text[k + 21..].chars().take_while(|c| *c != '"').collect();
            assert!(schemas.contains_key(&name), "{name} is named but not in components");
        }
        assert_eq!(doc["openapi"], "3.1.0");
    }
}
