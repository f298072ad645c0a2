// Shared by the actor-critic and PPO tests: a small network spec.
#pragma once
#include "rl/actor_critic.hpp"

namespace rl_test {

// A small actor-critic: 3 observations, 2 actions, actor hidden {5, 4}, critic hidden {6}.
inline wh::rl::ActorCriticSpec small_spec() {
  wh::rl::ActorCriticSpec s;
  s.obs_dim = 3;
  s.action_dim = 2;
  s.actor_hidden = {5, 4};
  s.critic_hidden = {6};
  return s;
}

}  // namespace rl_test
