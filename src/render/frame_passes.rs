//! The passes of one frame, borrowed apart from what they draw with (`Renderer::split`): which
//! struct draws each registry row, and which rows another pass or a host owns.

use super::debug_pass::DebugPass;
use super::hair_shadow_pass::HairShadowPass;
use super::hull_pass::HullPass;
use super::light_gizmo_pass::LightGizmoPass;
use super::pass::Pass;
use super::post_chain::PostChain;
use super::scene_pass::ScenePass;
use super::shadow_pass::ShadowPass;
use super::silhouette_pass::SilhouettePass;
use super::sky_pass::SkyPass;
use crate::shader::passes::PassId;

/// Every pass a renderer records, borrowed apart from what they draw with.
pub(super) struct FramePasses<'a> {
    pub shadow: Option<&'a mut ShadowPass>,
    pub scene: &'a mut ScenePass,
    pub hair_shadow: Option<&'a mut HairShadowPass>,
    pub hull: Option<&'a mut HullPass>,
    pub sky: &'a mut SkyPass,
    pub silhouettes: Option<&'a mut SilhouettePass>,
    pub debug: Option<&'a mut DebugPass>,
    pub light_gizmos: Option<&'a mut LightGizmoPass>,
    pub post: &'a mut PostChain,
}

impl<'a> FramePasses<'a> {
    /// The pass that draws registry row `id`: none where the adapter cannot run it, and for the
    /// rows another pass or host owns (the silhouettes' extraction is the silhouette pass's
    /// compute half, the normal lines the debug pass's, the flood the post chain's — it runs
    /// before each node that reads it, with that node's parameters —, present the hosts': it
    /// copies a finished frame into a window's texture). A new row must say here which it is.
    pub fn pass(self, id: PassId) -> Option<&'a mut dyn Pass> {
        match id {
            PassId::Shadow => self.shadow.map(|p| p as &mut dyn Pass),
            PassId::Scene => Some(self.scene),
            PassId::HairShadow => self.hair_shadow.map(|p| p as &mut dyn Pass),
            PassId::Hull => self.hull.map(|p| p as &mut dyn Pass),
            PassId::Sky => Some(self.sky),
            PassId::SilhouetteDraw => self.silhouettes.map(|p| p as &mut dyn Pass),
            PassId::Wireframe => self.debug.map(|p| p as &mut dyn Pass),
            PassId::LightGizmos => self.light_gizmos.map(|p| p as &mut dyn Pass),
            PassId::Post => Some(self.post),
            PassId::SilhouetteExtract | PassId::NormalLines | PassId::Flood | PassId::Present => {
                None
            }
        }
    }

    /// The same passes, borrowed again for one `pass` call.
    pub fn reborrow(&mut self) -> FramePasses<'_> {
        FramePasses {
            shadow: self.shadow.as_deref_mut(),
            scene: self.scene,
            hair_shadow: self.hair_shadow.as_deref_mut(),
            hull: self.hull.as_deref_mut(),
            sky: self.sky,
            silhouettes: self.silhouettes.as_deref_mut(),
            debug: self.debug.as_deref_mut(),
            light_gizmos: self.light_gizmos.as_deref_mut(),
            post: self.post,
        }
    }
}
