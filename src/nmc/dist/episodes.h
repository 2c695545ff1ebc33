// Episodes run over the ranks of a group (docs/distributed.md): each rank
// runs its share of the executor's batches, exactly the batches (and so the
// seeds) of a single process, and rank 0 gets every trace in order.
#ifndef NMC_DIST_EPISODES_H_
#define NMC_DIST_EPISODES_H_

#include <vector>

#include "nmc/agent/executor.h"
#include "nmc/dist/group.h"

namespace nmc::dist {

// The navigation of RunEpisodes over the group, unanswered: on rank 0 the
// traces of every spec in order (a single process's, episode for episode),
// on the others none. Rank 0 answers them (agent::AnswerEpisodes) if needed.
std::vector<task::Trace> RunEpisodesSharded(Group& group, const agent::LoadedAgent& agent,
                                            const std::vector<agent::EpisodeSpec>& specs,
                                            agent::FeatureExtractor* features,
                                            const agent::ExecutorConfig& config,
                                            bool progress = false);

// The features of `queries` in order ([n, F]): in a group each rank
// encodes its share and every rank gets all of them; without one
// (group == nullptr), features->Features(queries).
torch::Tensor FeaturesOver(Group* group, agent::FeatureExtractor* features,
                           const std::vector<agent::PoseQuery>& queries);

}  // namespace nmc::dist

#endif  // NMC_DIST_EPISODES_H_
