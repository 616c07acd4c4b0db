//! The service's contract: an OpenAPI 3.1 document built from the Rust types of the requests
//! and answers (utoipa), served at `GET /api/v1/openapi.json`. Every operation may also answer
//! an error as `application/problem+json` (the `4XX` and `5XX` responses, schema `Problem`).

use axum::Json;
use utoipa::openapi::schema::{ObjectBuilder, Schema, Type};
use utoipa::openapi::{ContentBuilder, OpenApi as Document, Ref, RefOr, ResponseBuilder};
use utoipa::{Modify, OpenApi, ToSchema};

use super::spec_schema::StoredSpec;
use super::{calibrations, datasets, experiments, fits, flow_curve, paper, plots, problem, results, runs, sweeps};
use crate::spec::Spec;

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
        results::summary,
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

#[cfg(test)]
mod tests {
    use super::*;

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
