//! `rheolab paper`: a claim of the paper judged on its reduced case, as the command does it.

use rheolab::paper;

/// Fig 26 is the cheapest figure: its lattice breaks up within the first 0.05 s of 0.4 s,
/// so the run stops after a few hundred steps. The row must say so in each column: as physics
/// the claim (a break-up by 0.4 s) holds; as the figure shows it (rings from 0.16 s) it does
/// not, the break being three times too early; the elastic mode that breaks it has no
/// stabiliser, and the column says so; there is no twin.
#[test]
fn the_paper_command_judges_the_break_up_of_fig_26_on_its_run_in_four_columns() {
    let only = ["26".to_string()];
    let points = paper::points(paper::Size::Quick, &only).expect("the reduced Fig 26 case expands");
    assert_eq!(
        points.len(),
        1,
        "Fig 26 is one run, with no stabilised run: {:?}",
        points.iter().map(|p| p.variant).collect::<Vec<_>>()
    );
    let outcomes: Vec<_> = points.into_iter().map(paper::run).collect();
    let rows = paper::judge(&outcomes, &only);
    assert_eq!(rows.len(), 1);
    let row = &rows[0];
    assert_eq!(row.figure, "Fig 26");
    assert!(row.as_physics.measured.starts_with("unstable at t = "), "{}", row.as_physics.measured);
    assert_eq!(row.as_physics.holds, Some(true), "{row:?}");
    assert_eq!(row.as_shown.holds, Some(false), "{row:?}");
    assert!(row.as_shown.criterion.contains("0.16 s"), "{}", row.as_shown.criterion);
    assert_eq!(row.stabilised.holds, None);
    assert!(row.stabilised.criterion.contains("Elastic mode"), "{}", row.stabilised.criterion);
    assert_eq!(row.twin.holds, None);
    assert!(row.wall_time_s > 0.0);
}

#[test]
fn an_unknown_figure_is_refused_with_the_list_of_figures() {
    let refused = paper::points(paper::Size::Quick, &["99".to_string()]).err().expect("no Fig 99");
    assert!(refused.contains("Fig 11") && refused.contains("Fig 37"), "{refused}");
}

/// A paper case submitted to the service is recognised as that case: its run's spec hash is
/// among the case's hashes in `GET /paper`, and the case names its row of docs/paper.md, which
/// `GET /paper` carries with its anchor (the dashboard links a run to `/paper.html#ANCHOR`).
#[test]
fn a_paper_case_run_through_the_service_links_to_its_row_of_docs_paper_md() {
    let dir = tempfile::tempdir().unwrap();
    let server = crate::service::Server::spawn(&dir.path().join("r.db"), |c| c.jobs.workers = 0);
    let catalogue = server.json("/paper");
    let case = catalogue["cases"].as_array().unwrap().iter().find(|c| c["name"] == "fig23_newtonian_pipe").unwrap();
    let (status, run) = server.post_json("/experiments", &case["reduced"]);
    assert_eq!(status, 201, "{run}");
    let hash = run["spec_hash"].as_str().unwrap();
    assert!(case["spec_hashes"].as_array().unwrap().iter().any(|h| h == hash), "{hash} not among the case's hashes");
    assert_eq!(case["rows"], serde_json::json!(["fig-23"]));
    let row = catalogue["rows"].as_array().unwrap().iter().find(|r| r["anchor"] == "fig-23").unwrap();
    assert_eq!(row["figure"], "Fig 23");
    assert!(row["cells"][1].as_str().unwrap().contains("parabola"), "{row}");
    let site = server.base.trim_end_matches("/api/v1");
    let page = server.agent.get(format!("{site}/paper.html")).call().unwrap().body_mut().read_to_string().unwrap();
    assert!(page.contains("api('/paper')"), "{page}");
}
