// Tests learner/config.{h,cc}: documented defaults, text round trips, parse errors, --set
// overrides for every field type, validation rules and the atomic config writer.
#include "learner/config.h"

#include <gmock/gmock.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/dynamic_message.h>
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/message_differencer.h>
#include <google/protobuf/wrappers.pb.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "common/nn/matmul_precision.h"
#include "learner/agent_options.h"
#include "learner/presets.h"
#include "tests/support/temp_dir.h"

namespace dfc::learner {
namespace {

using ::google::protobuf::util::MessageDifferencer;
using ::testing::HasSubstr;

RunConfig Overridden(const std::string& assignment) {
  RunConfig cfg = DefaultRunConfig();
  const Status s = ApplyOverride(&cfg, assignment);
  EXPECT_TRUE(s.ok()) << assignment << ": " << s.message();
  return cfg;
}

std::string OverrideError(const std::string& assignment) {
  RunConfig cfg = DefaultRunConfig();
  const RunConfig before = cfg;
  const Status s = ApplyOverride(&cfg, assignment);
  EXPECT_FALSE(s.ok()) << assignment << " was accepted";
  EXPECT_TRUE(MessageDifferencer::Equals(cfg, before)) << "a failed override changed the config";
  return s.message();
}

std::string ValidationError(const std::string& assignment) {
  RunConfig cfg = Overridden(assignment);
  const Status s = Validate(cfg);
  EXPECT_FALSE(s.ok()) << assignment << " passed validation";
  return s.message();
}

TEST(ConfigDefaults, MatchThePapers) {
  const RunConfig cfg = DefaultRunConfig();
  const AgentConfig& a = cfg.agent();
  EXPECT_EQ(a.agent(), "dfc");
  EXPECT_EQ(HiddenDims(a), (std::vector<int>{512, 512, 512, 512}));
  EXPECT_FALSE(a.actor_layer_norm());
  EXPECT_TRUE(a.critic_layer_norm());
  EXPECT_DOUBLE_EQ(a.discount(), 0.99);
  EXPECT_DOUBLE_EQ(a.target_tau(), 0.005);
  EXPECT_DOUBLE_EQ(a.alpha(), 10);
  EXPECT_EQ(a.flow_steps(), 10);
  EXPECT_EQ(a.q_agg(), "mean");
  EXPECT_EQ(a.num_critics(), 2);
  EXPECT_FALSE(a.normalize_q_loss());
  EXPECT_DOUBLE_EQ(a.actor_lr(), 3e-4);
  EXPECT_DOUBLE_EQ(a.critic_lr(), 3e-4);
  EXPECT_DOUBLE_EQ(a.flow_critic_lr(), 1e-4);
  EXPECT_EQ(a.num_return_samples(), 51);
  EXPECT_EQ(a.main_critic(), "noise");
  EXPECT_DOUBLE_EQ(a.huber_kappa(), 1.0);
  EXPECT_TRUE(a.tau_per_sample());
  EXPECT_DOUBLE_EQ(a.exploration_noise(), -1);  // the agent's default (ExplorationNoise)
  EXPECT_EQ(a.batch_size(), 256);
  EXPECT_EQ(a.return_ode_matmul(), "strassen");
  EXPECT_EQ(a.matmul_precision(), "fp32");

  EXPECT_EQ(cfg.dataset(), "");
  EXPECT_EQ(cfg.env(), "");
  EXPECT_EQ(cfg.steps(), 1000000);
  EXPECT_EQ(cfg.o2o_offline_steps(), 1000000);  // FQL's O2O: 1M offline, then 1M online
  EXPECT_EQ(cfg.online_steps(), 1000000);
  EXPECT_DOUBLE_EQ(cfg.o2o_alpha(), 0);  // = agent.alpha
  EXPECT_EQ(cfg.seed(), 0);
  EXPECT_EQ(cfg.threads(), 0);
  EXPECT_EQ(cfg.log_every(), 1000);
  EXPECT_EQ(cfg.checkpoint_every(), 100000);
  EXPECT_EQ(cfg.eval_every(), 100000);
  EXPECT_EQ(cfg.eval_episodes(), 50);
  EXPECT_EQ(cfg.preset(), "");
  EXPECT_TRUE(Validate(cfg).ok()) << Validate(cfg).message();
}

TEST(ConfigDefaults, EmptyMessageReadsAsTheDefaults) {
  // A config file that says nothing must train exactly like DefaultRunConfig().
  const RunConfig empty;
  EXPECT_EQ(HiddenDims(empty.agent()), (std::vector<int>{512, 512, 512, 512}));
  EXPECT_TRUE(MessageDifferencer::Equals(MakeExplicit(empty), DefaultRunConfig()));
  EXPECT_EQ(ToText(empty), ToText(DefaultRunConfig()));
}

TEST(ConfigDefaults, DefaultRunConfigSetsEveryField) {
  const RunConfig cfg = DefaultRunConfig();
  const auto* run = RunConfig::descriptor();
  const auto* agent = AgentConfig::descriptor();
  for (int i = 0; i < run->field_count(); ++i) {
    EXPECT_TRUE(cfg.GetReflection()->HasField(cfg, run->field(i))) << run->field(i)->name();
  }
  for (int i = 0; i < agent->field_count(); ++i) {
    const auto* f = agent->field(i);
    if (f->is_repeated()) {
      EXPECT_GT(cfg.agent().GetReflection()->FieldSize(cfg.agent(), f), 0) << f->name();
    } else {
      EXPECT_TRUE(cfg.agent().GetReflection()->HasField(cfg.agent(), f)) << f->name();
    }
  }
}

TEST(ConfigText, RoundTripGivesAnEqualMessage) {
  RunConfig cfg = DefaultRunConfig();
  cfg.mutable_agent()->set_agent("fql");
  cfg.mutable_agent()->set_alpha(300);
  cfg.mutable_agent()->set_actor_lr(1.2345678901234e-5);
  cfg.mutable_agent()->clear_hidden_dims();
  cfg.mutable_agent()->add_hidden_dims(64);
  cfg.mutable_agent()->add_hidden_dims(32);
  cfg.set_dataset("/data/some path/with \"quotes\".npz");
  cfg.set_steps(1234567890123);
  cfg.set_seed(-7);

  const std::string text = ToText(cfg);
  StatusOr<RunConfig> parsed = ParseRunConfigText(text, "<test>");
  ASSERT_TRUE(parsed.ok()) << parsed.status().message() << "\n" << text;
  EXPECT_TRUE(MessageDifferencer::Equals(*parsed, cfg)) << text;
  EXPECT_EQ(ToText(*parsed), text);
}

TEST(ConfigText, PrintsEveryFieldIncludingDefaults) {
  const std::string text = ToText(RunConfig());
  for (const auto* desc : {RunConfig::descriptor(), AgentConfig::descriptor()}) {
    for (int i = 0; i < desc->field_count(); ++i) {
      EXPECT_THAT(text, HasSubstr(desc->field(i)->name() + ":")) << text;
    }
  }
  EXPECT_THAT(text, HasSubstr("hidden_dims: [512, 512, 512, 512]"));
  EXPECT_THAT(text, HasSubstr("flow_critic_lr: 0.0001"));
}

TEST(ConfigText, OmittedFieldsReadAsDefaults) {
  StatusOr<RunConfig> cfg =
      ParseRunConfigText("steps: 5\nagent { alpha: 3 hidden_dims: [8, 9] }\n", "<test>");
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  EXPECT_EQ(cfg->steps(), 5);
  EXPECT_DOUBLE_EQ(cfg->agent().alpha(), 3);
  EXPECT_EQ(HiddenDims(cfg->agent()), (std::vector<int>{8, 9}));
  EXPECT_DOUBLE_EQ(cfg->agent().discount(), 0.99);
  EXPECT_EQ(cfg->eval_episodes(), 50);
}

TEST(ConfigText, ParseErrorNamesSourceLineAndColumn) {
  // Line 3, column 10 (1-based): the value of "alpha" is not a number.
  StatusOr<RunConfig> bad = ParseRunConfigText("steps: 10\nagent {\n  alpha: x\n}\n", "run.cfg");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("run.cfg:3:10")) << bad.status().message();

  StatusOr<RunConfig> unknown = ParseRunConfigText("\n\n  no_such_field: 1\n", "x.cfg");
  ASSERT_FALSE(unknown.ok());
  EXPECT_THAT(unknown.status().message(), HasSubstr("x.cfg:3:"));
  EXPECT_THAT(unknown.status().message(), HasSubstr("no_such_field"));
}

TEST(ConfigText, LoadFileNamesThePath) {
  testing::ScopedTempDir dir;
  const std::string path = dir.File("bad.cfg");
  std::ofstream(path) << "agent {\n  discount: 0.995\n  q_agg: \n";
  StatusOr<RunConfig> bad = LoadRunConfigFile(path);
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr(path + ":"));

  StatusOr<RunConfig> missing = LoadRunConfigFile(dir.File("missing.cfg"));
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(missing.status().message(), HasSubstr("missing.cfg"));
}

TEST(ConfigText, WriteThenLoadIsTheEffectiveConfig) {
  testing::ScopedTempDir dir;
  RunConfig cfg;
  cfg.mutable_agent()->set_alpha(1000);
  const std::string path = dir.File("effective.cfg");
  ASSERT_TRUE(WriteRunConfigFile(cfg, path).ok());
  StatusOr<RunConfig> loaded = LoadRunConfigFile(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  EXPECT_TRUE(MessageDifferencer::Equals(*loaded, MakeExplicit(cfg)));
  // Overwriting is atomic: no temp file stays behind.
  ASSERT_TRUE(WriteRunConfigFile(DefaultRunConfig(), path).ok());
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    ++files;
    EXPECT_EQ(entry.path().filename(), "effective.cfg");
  }
  EXPECT_EQ(files, 1);
  EXPECT_DOUBLE_EQ(LoadRunConfigFile(path)->agent().alpha(), 10);
}

TEST(ConfigText, WriteIntoMissingDirectoryFails) {
  testing::ScopedTempDir dir;
  const Status s = WriteRunConfigFile(DefaultRunConfig(), dir.File("no/such/dir/run.cfg"));
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("run.cfg"));
}

TEST(ConfigOverride, EveryScalarTypeInRunConfig) {
  EXPECT_DOUBLE_EQ(Overridden("agent.alpha=3").agent().alpha(), 3);  // double
  EXPECT_DOUBLE_EQ(Overridden("agent.actor_lr=1e-5").agent().actor_lr(), 1e-5);
  EXPECT_EQ(Overridden("agent.batch_size=64").agent().batch_size(), 64);  // int32
  EXPECT_EQ(Overridden("steps=9000000000").steps(), 9000000000LL);        // int64
  EXPECT_EQ(Overridden("seed=-3").seed(), -3);
  EXPECT_TRUE(Overridden("agent.normalize_q_loss=true").agent().normalize_q_loss());  // bool
  EXPECT_FALSE(Overridden("agent.critic_layer_norm=0").agent().critic_layer_norm());
  EXPECT_TRUE(Overridden("actor_layer_norm=1").agent().actor_layer_norm());
  EXPECT_EQ(Overridden("agent.q_agg=min").agent().q_agg(), "min");  // string
  EXPECT_EQ(Overridden("dataset=/tmp/a=b.npz").dataset(), "/tmp/a=b.npz");
  EXPECT_EQ(Overridden("env=").env(), "");
}

TEST(ConfigOverride, ShortFormsSearchRunConfigThenAgentConfig) {
  EXPECT_DOUBLE_EQ(Overridden("alpha=3").agent().alpha(), 3);
  EXPECT_EQ(Overridden("steps=20").steps(), 20);
  EXPECT_EQ(Overridden("flow_steps=4").agent().flow_steps(), 4);
  EXPECT_EQ(Overridden("steps=20").agent().flow_steps(), 10);
  // RunConfig.agent is a message, so the bare name means the agent's name.
  EXPECT_EQ(Overridden("agent=fql").agent().agent(), "fql");
  EXPECT_EQ(Overridden(" discount = 0.995").agent().discount(), 0.995);
}

TEST(ConfigOverride, RepeatedFieldsTakeCommaLists) {
  EXPECT_EQ(HiddenDims(Overridden("hidden_dims=256,256").agent()), (std::vector<int>{256, 256}));
  EXPECT_EQ(HiddenDims(Overridden("agent.hidden_dims=32").agent()), (std::vector<int>{32}));
  EXPECT_EQ(HiddenDims(Overridden("hidden_dims= 8, 16 ,32").agent()),
            (std::vector<int>{8, 16, 32}));
  // Empty clears the list, which then reads as the default widths.
  const RunConfig cleared = Overridden("hidden_dims=");
  EXPECT_EQ(cleared.agent().hidden_dims_size(), 0);
  EXPECT_EQ(HiddenDims(cleared.agent()), (std::vector<int>{512, 512, 512, 512}));
  EXPECT_THAT(OverrideError("hidden_dims=256,x"), HasSubstr("\"x\""));
  EXPECT_THAT(OverrideError("hidden_dims=256,,256"), HasSubstr("hidden_dims"));
}

TEST(ConfigOverride, OtherTypesThroughReflection) {
  // RunConfig has no float, unsigned or enum field; the same code serves any schema.
  google::protobuf::FloatValue f;
  ASSERT_TRUE(ApplyFieldAssignment(&f, "value=0.25").ok());
  EXPECT_FLOAT_EQ(f.value(), 0.25f);
  EXPECT_FALSE(ApplyFieldAssignment(&f, "value=1e39").ok());

  google::protobuf::UInt32Value u32;
  ASSERT_TRUE(ApplyFieldAssignment(&u32, "value=4294967295").ok());
  EXPECT_EQ(u32.value(), 4294967295u);
  EXPECT_FALSE(ApplyFieldAssignment(&u32, "value=4294967296").ok());
  EXPECT_FALSE(ApplyFieldAssignment(&u32, "value=-1").ok());

  google::protobuf::UInt64Value u64;
  ASSERT_TRUE(ApplyFieldAssignment(&u64, "value=18446744073709551615").ok());
  EXPECT_EQ(u64.value(), 18446744073709551615ull);

  google::protobuf::FieldDescriptorProto field;
  ASSERT_TRUE(ApplyFieldAssignment(&field, "type=TYPE_FLOAT").ok());
  EXPECT_EQ(field.type(), google::protobuf::FieldDescriptorProto::TYPE_FLOAT);
  ASSERT_TRUE(ApplyFieldAssignment(&field, "type=3").ok());  // by number: TYPE_INT64
  EXPECT_EQ(field.type(), google::protobuf::FieldDescriptorProto::TYPE_INT64);
  const Status bad = ApplyFieldAssignment(&field, "type=TYPE_NOPE");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.message(), HasSubstr("TYPE_DOUBLE"));  // lists the allowed names
  // Dotted path into a nested message of another schema, and its short form.
  ASSERT_TRUE(ApplyFieldAssignment(&field, "options.packed=true").ok());
  EXPECT_TRUE(field.options().packed());
  ASSERT_TRUE(ApplyFieldAssignment(&field, "lazy=true").ok());
  EXPECT_TRUE(field.options().lazy());
}

TEST(ConfigOverride, UnknownFieldListsNearestNames) {
  const std::string typo = OverrideError("agent.alpah=3");
  EXPECT_THAT(typo, HasSubstr("unknown field"));
  EXPECT_THAT(typo, HasSubstr("\"alpha\""));
  EXPECT_THAT(typo, HasSubstr("batch_size"));  // the message's whole field list

  const std::string short_typo = OverrideError("flow_step=3");
  EXPECT_THAT(short_typo, HasSubstr("\"agent.flow_steps\""));

  EXPECT_THAT(OverrideError("nothing_like_this=1"), HasSubstr("eval_episodes"));
  EXPECT_THAT(OverrideError("agent.alpha.x=1"), HasSubstr("not a message"));
  EXPECT_THAT(OverrideError("nope.alpha=1"), HasSubstr("unknown field"));
}

TEST(ConfigOverride, BadValuesAndSyntax) {
  EXPECT_THAT(OverrideError("agent.alpha=ten"), HasSubstr("bad value \"ten\""));
  EXPECT_THAT(OverrideError("agent.alpha="), HasSubstr("finite number"));
  EXPECT_THAT(OverrideError("agent.alpha=nan"), HasSubstr("finite number"));
  EXPECT_THAT(OverrideError("agent.alpha=3x"), HasSubstr("agent.alpha"));
  EXPECT_THAT(OverrideError("agent.batch_size=2.5"), HasSubstr("integer"));
  EXPECT_THAT(OverrideError("agent.batch_size=3000000000"), HasSubstr("2147483647"));
  EXPECT_THAT(OverrideError("steps=99999999999999999999"), HasSubstr("integer"));
  EXPECT_THAT(OverrideError("agent.tau_per_sample=maybe"), HasSubstr("true, false"));
  EXPECT_THAT(OverrideError("agent.alpha"), HasSubstr("no '='"));
  EXPECT_THAT(OverrideError("=3"), HasSubstr("empty field name"));
  EXPECT_THAT(OverrideError("agent.agent.x=1"), HasSubstr("not a message"));
  EXPECT_THAT(OverrideError("agent.=1"), HasSubstr("unknown field"));
}

TEST(ConfigOverride, MessageFieldIsNotATarget) {
  google::protobuf::FieldDescriptorProto field;
  const Status s = ApplyFieldAssignment(&field, "options=1");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("is a message"));
  // A repeated message field is no target either, and the failed attempt changes nothing.
  google::protobuf::FileDescriptorProto file;
  file.add_message_type()->set_name("M");
  const Status list = ApplyFieldAssignment(&file, "message_type=");
  ASSERT_FALSE(list.ok());
  EXPECT_THAT(list.message(), HasSubstr("list of messages"));
  EXPECT_EQ(file.message_type_size(), 1);
}

TEST(ConfigOverride, AmbiguousShortNameNeedsTheDottedPath) {
  // RunConfig has no clash, so build a schema with one: Outer { A a; B b; }, both with `x`.
  google::protobuf::FileDescriptorProto file;
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(
      R"pb(
        name: "clash.proto"
        package: "clash"
        message_type {
          name: "A"
          field { name: "x" number: 1 label: LABEL_OPTIONAL type: TYPE_INT32 }
        }
        message_type {
          name: "B"
          field { name: "x" number: 1 label: LABEL_OPTIONAL type: TYPE_INT32 }
        }
        message_type {
          name: "Outer"
          field {
            name: "a"
            number: 1
            label: LABEL_OPTIONAL
            type: TYPE_MESSAGE
            type_name: ".clash.A"
          }
          field {
            name: "b"
            number: 2
            label: LABEL_OPTIONAL
            type: TYPE_MESSAGE
            type_name: ".clash.B"
          }
        }
      )pb",
      &file));
  google::protobuf::DescriptorPool pool;
  ASSERT_NE(pool.BuildFile(file), nullptr);
  google::protobuf::DynamicMessageFactory factory(&pool);
  std::unique_ptr<google::protobuf::Message> outer(
      factory.GetPrototype(pool.FindMessageTypeByName("clash.Outer"))->New());

  const Status s = ApplyFieldAssignment(outer.get(), "x=1");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("ambiguous"));
  EXPECT_THAT(s.message(), HasSubstr("a.x or b.x"));
  ASSERT_TRUE(ApplyFieldAssignment(outer.get(), "b.x=7").ok());
  std::string text;
  google::protobuf::TextFormat::PrintToString(*outer, &text);
  EXPECT_THAT(text, HasSubstr("b {\n  x: 7\n}"));
}

TEST(ConfigOverride, TopLevelFieldWinsOverNestedOnes) {
  google::protobuf::FileDescriptorProto file;
  ASSERT_TRUE(ApplyFieldAssignment(&file, "name=x.proto").ok());
  EXPECT_EQ(file.name(), "x.proto");
  EXPECT_FALSE(file.options().has_java_package());
  ASSERT_TRUE(ApplyFieldAssignment(&file, "java_package=a.b").ok());  // options.java_package
  EXPECT_EQ(file.options().java_package(), "a.b");
}

TEST(ConfigValidate, DefaultsAndPresetsOfFieldsPass) {
  EXPECT_TRUE(Validate(DefaultRunConfig()).ok());
  EXPECT_TRUE(Validate(RunConfig()).ok());
  for (const char* ok :
       {"agent=fql", "agent=fc", "agent=dc", "main_critic=quantile_head", "discount=1",
        "target_tau=1", "alpha=0", "exploration_noise=0", "threads=4", "eval_every=0",
        "return_ode_matmul=classic", "agent=sac", "online_warmup=0",
        "matmul_precision=bf16_inference", "matmul_precision=fp32"}) {
    const Status s = Validate(Overridden(ok));
    EXPECT_TRUE(s.ok()) << ok << ": " << s.message();
  }
}

TEST(ConfigValidate, EachRuleNamesFieldValueAndRange) {
  EXPECT_THAT(ValidationError("agent=td3"), HasSubstr("agent.agent = \"td3\": must be one of"));
  EXPECT_THAT(ValidationError("online_warmup=-2"), HasSubstr("online_warmup = -2: must be >= 0"));
  EXPECT_THAT(ValidationError("q_agg=max"), HasSubstr("agent.q_agg = \"max\": must be one of"));
  EXPECT_THAT(ValidationError("main_critic=iqn"), HasSubstr("agent.main_critic = \"iqn\""));
  EXPECT_THAT(ValidationError("return_ode_matmul=fast"),
              HasSubstr("agent.return_ode_matmul = \"fast\": must be one of"));
  EXPECT_THAT(ValidationError("matmul_precision=bf16"),
              HasSubstr("agent.matmul_precision = \"bf16\": must be one of fp32, bf16_inference"));
  EXPECT_THAT(ValidationError("hidden_dims=256,0"),
              HasSubstr("agent.hidden_dims[1] = 0: must be > 0"));
  EXPECT_THAT(ValidationError("discount=0"), HasSubstr("agent.discount = 0: must be in (0, 1]"));
  EXPECT_THAT(ValidationError("discount=1.5"), HasSubstr("agent.discount = 1.5"));
  EXPECT_THAT(ValidationError("target_tau=0"),
              HasSubstr("agent.target_tau = 0: must be in (0, 1]"));
  EXPECT_THAT(ValidationError("target_tau=2"), HasSubstr("agent.target_tau = 2"));
  EXPECT_THAT(ValidationError("alpha=-1"), HasSubstr("agent.alpha = -1: must be >= 0"));
  EXPECT_THAT(ValidationError("flow_steps=0"), HasSubstr("agent.flow_steps = 0: must be > 0"));
  EXPECT_THAT(ValidationError("num_critics=0"), HasSubstr("agent.num_critics = 0"));
  EXPECT_THAT(ValidationError("actor_lr=0"), HasSubstr("agent.actor_lr = 0: must be > 0"));
  EXPECT_THAT(ValidationError("critic_lr=-1e-4"), HasSubstr("agent.critic_lr = -0.0001"));
  EXPECT_THAT(ValidationError("flow_critic_lr=0"), HasSubstr("agent.flow_critic_lr = 0"));
  EXPECT_THAT(ValidationError("num_return_samples=0"),
              HasSubstr("agent.num_return_samples = 0: must be > 0"));
  EXPECT_THAT(ValidationError("huber_kappa=0"), HasSubstr("agent.huber_kappa = 0"));
  EXPECT_THAT(ValidationError("exploration_noise=-0.1"),
              HasSubstr("agent.exploration_noise = -0.1: must be >= 0"));
  EXPECT_THAT(ValidationError("o2o_alpha=-1"), HasSubstr("o2o_alpha = -1: must be >= 0"));
  EXPECT_THAT(ValidationError("online_steps=-1"), HasSubstr("online_steps = -1: must be >= 0"));
  EXPECT_THAT(ValidationError("o2o_offline_steps=-2"), HasSubstr("o2o_offline_steps = -2"));
  EXPECT_THAT(ValidationError("batch_size=0"), HasSubstr("agent.batch_size = 0: must be > 0"));
  EXPECT_THAT(ValidationError("steps=0"), HasSubstr("steps = 0: must be > 0"));
  EXPECT_THAT(ValidationError("threads=-1"), HasSubstr("threads = -1: must be >= 0"));
  EXPECT_THAT(ValidationError("log_every=-1"), HasSubstr("log_every = -1"));
  EXPECT_THAT(ValidationError("checkpoint_every=-1"), HasSubstr("checkpoint_every = -1"));
  EXPECT_THAT(ValidationError("eval_every=-5"), HasSubstr("eval_every = -5"));
  EXPECT_THAT(ValidationError("eval_episodes=-1"), HasSubstr("eval_episodes = -1"));
}

// q_agg is FQL's ensemble aggregation; the single-critic agents refuse min rather than ignore it.
TEST(ConfigValidate, QaggMinIsFqlOnly) {
  RunConfig fql = Overridden("agent=fql");
  ASSERT_TRUE(ApplyOverride(&fql, "q_agg=min").ok());
  EXPECT_TRUE(Validate(fql).ok());
  for (const char* agent : {"dfc", "fc", "dc"}) {
    RunConfig c = Overridden(std::string("agent=") + agent);
    ASSERT_TRUE(ApplyOverride(&c, "q_agg=min").ok());
    const Status s = Validate(c);
    ASSERT_FALSE(s.ok()) << agent;
    EXPECT_THAT(s.message(), HasSubstr("agent.q_agg = min with agent " + std::string(agent)));
    EXPECT_THAT(s.message(), HasSubstr("single critic"));
    EXPECT_THAT(s.message(), HasSubstr("set q_agg=mean"));
  }
}

// Official FQL acts with its one-step policy's own noise and adds none; DFC's table gives 0.3.
TEST(ExplorationNoise, PerAgentDefaultsAndAnExplicitValueWins) {
  EXPECT_DOUBLE_EQ(ExplorationNoise(Overridden("agent=fql").agent()), 0.0);
  for (const char* agent : {"dfc", "fc", "dc"}) {
    EXPECT_DOUBLE_EQ(ExplorationNoise(Overridden(std::string("agent=") + agent).agent()), 0.3)
        << agent;
  }
  RunConfig fql = Overridden("agent=fql");
  ASSERT_TRUE(ApplyOverride(&fql, "exploration_noise=0.1").ok());
  EXPECT_DOUBLE_EQ(ExplorationNoise(fql.agent()), 0.1);
  EXPECT_DOUBLE_EQ(ExplorationNoise(Overridden("exploration_noise=0").agent()), 0.0);
  EXPECT_TRUE(Validate(Overridden("exploration_noise=-1")).ok());
}

TEST(AgentOptionsFromConfig, ReturnOdeMatmulPicksTheOdeProducts) {
  EXPECT_TRUE(AgentOptionsFromConfig(DefaultRunConfig(), 4, 2).return_ode_strassen);
  EXPECT_FALSE(
      AgentOptionsFromConfig(Overridden("return_ode_matmul=classic"), 4, 2).return_ode_strassen);
}

// matmul_precision reaches the agent's options; the default and every preset keep fp32.
TEST(AgentOptionsFromConfig, MatmulPrecisionIsParsedAndPresetsKeepFp32) {
  EXPECT_EQ(AgentOptionsFromConfig(DefaultRunConfig(), 4, 2).matmul_precision,
            nn::MatmulPrecision::kFp32);
  EXPECT_EQ(
      AgentOptionsFromConfig(Overridden("matmul_precision=bf16_inference"), 4, 2).matmul_precision,
      nn::MatmulPrecision::kBf16Inference);
  for (const std::string& preset : PresetNames()) {
    RunConfig c = DefaultRunConfig();
    ASSERT_TRUE(ApplyPreset(&c, preset).ok()) << preset;
    EXPECT_EQ(c.agent().matmul_precision(), "fp32") << preset;
  }
}

// config.txt says what the gradient-free products run on the host that wrote it, as a comment
// (the file still parses back to the config).
TEST(ConfigText, TheHeaderNamesTheKernelSetAndPrecision) {
  testing::ScopedTempDir dir;
  const std::string path = dir.File("config.txt");
  RunConfig cfg = Overridden("matmul_precision=bf16_inference");
  ASSERT_TRUE(WriteRunConfigFile(cfg, path).ok());
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THAT(
      text,
      HasSubstr("# matmul: " + nn::DescribePrecision(nn::MatmulPrecision::kBf16Inference) + " ("));
  StatusOr<RunConfig> loaded = LoadRunConfigFile(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  EXPECT_EQ(loaded->agent().matmul_precision(), "bf16_inference");
}

}  // namespace
}  // namespace dfc::learner
