//! What happens when campaigns finish: the analysis is computed and stored. Also run at start,
//! so a campaign that finished while the server was down is analysed when it comes back.

use crate::analysis::analyse;
use crate::api::Shared;
use uuid::Uuid;
use wire::CampaignState;

/// Fits a finished campaign and stores the analysis (an analysis that fails is stored with its
/// error, so the campaign does not look forever pending).
pub async fn analyse_campaign(state: &Shared, id: Uuid) {
    let result = async {
        let view = state.store.campaign(id).await?;
        let runs = state.store.runs(id).await?;
        let analysis = analyse(&view, &runs);
        state.store.set_analysis(id, &analysis).await?;
        Ok::<_, crate::store::StoreError>(analysis.get("error").and_then(|e| e.as_str()).map(str::to_string))
    }
    .await;
    match result {
        Ok(None) => tracing::info!(campaign = %id, "analysed"),
        Ok(Some(e)) => tracing::warn!(campaign = %id, "no fit: {e}"),
        Err(e) => tracing::error!(campaign = %id, "analysis not stored: {e}"),
    }
}

/// Analyses every finished campaign that has no analysis yet.
pub async fn catch_up(state: &Shared) {
    let Ok(campaigns) = state.store.campaigns().await else { return };
    for c in campaigns {
        if matches!(c.state, CampaignState::Done | CampaignState::Failed) && !c.analysed {
            analyse_campaign(state, c.id).await;
        }
    }
}
