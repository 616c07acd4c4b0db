//! The service's contract: an OpenAPI 3.1 document built from the Rust types of the requests
//! and answers (utoipa), served at `GET /api/v1/openapi.json`. Every operation may also answer
//! an error as `application/problem+json` (the `4XX` and `5XX` responses, schema `Problem`).

use axum::Json;
use utoipa::openapi::schema::{ObjectBuilder, OneOfBuilder, Schema, Type};
use utoipa::openapi::{ContentBuilder, OpenApi as Document, Ref, RefOr, ResponseBuilder};
use utoipa::{Modify, OpenApi, PartialSchema, ToSchema};

use super::{experiments, plots, problem, results, runs, sweeps};
use crate::scene::{channel, collapse, oscillatory_shear, pipe, slab};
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
        sweeps::phase_map,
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
    ),
    components(schemas(problem::Body, Spec)),
    modifiers(&ProblemAnswers)
)]
struct Contract;

/// The contract as JSON.
pub fn document_json() -> serde_json::Value {
    serde_json::to_value(Contract::openapi()).expect("the contract serialises")
}

/// This document.
#[utoipa::path(get, path = "/api/v1/openapi.json", tag = "service",
    responses((status = 200, description = "The OpenAPI 3.1 document of this service", body = Object)))]
pub async fn document() -> Json<Document> {
    Json(Contract::openapi())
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

/// Collects `T`'s schema and those it names into `schemas` and gives a reference to it.
type Part = fn(&mut Vec<(String, RefOr<Schema>)>) -> Ref;

fn part<T: ToSchema>(schemas: &mut Vec<(String, RefOr<Schema>)>) -> Ref {
    schemas.push((T::name().into(), T::schema()));
    T::schemas(schemas);
    Ref::from_schema_name(T::name())
}

/// Each scene's name with its geometry and drive.
const SCENE_PARTS: [(&str, Part, Part); 4] = [
    ("oscillatory_shear", part::<slab::Plates>, part::<oscillatory_shear::Drive>),
    ("pipe", part::<pipe::Geometry>, part::<pipe::Drive>),
    ("collapse", part::<collapse::Geometry>, part::<collapse::Drive>),
    ("channel", part::<slab::Plates>, part::<channel::Drive>),
];

/// A spec's schema: one object per scene, its `scene` naming it; the schemas it names go to
/// `schemas`.
fn spec_schema(schemas: &mut Vec<(String, RefOr<Schema>)>) -> Schema {
    let mut one_of = OneOfBuilder::new().description(Some(
        "An experiment: the scene and its parts. In a request every part but `geometry` and `drive` \
         may be left out, and so may any field with a default (its description names it); a \
         stored (normalised) spec has every field.",
    ));
    for (name, geometry, drive) in SCENE_PARTS {
        let scene = ObjectBuilder::new()
            .property("scene", ObjectBuilder::new().schema_type(Type::String).enum_values(Some([name])))
            .required("scene")
            .property("fluid", part::<Fluid>(schemas))
            .property("lattice", part::<LatticeSpec>(schemas))
            .property("geometry", geometry(schemas))
            .required("geometry")
            .property("drive", drive(schemas))
            .required("drive")
            .property("run", part::<RunSpec>(schemas));
        one_of = one_of.item(scene);
    }
    one_of.into()
}

impl PartialSchema for Spec {
    fn schema() -> RefOr<Schema> {
        spec_schema(&mut Vec::new()).into()
    }
}

impl ToSchema for Spec {
    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        spec_schema(schemas);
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
