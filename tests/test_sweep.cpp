// Sweep runner: summaries as the runner reads them, case validation, the local pool (all
// cases run, failures reported while the rest go on, resume, same table for 1 and 2 workers),
// progress, and the guards around MPI launch. The cases are tests/sweep_fake_case.cpp.
#include "crackle/sweep/sweep.hpp"

#include <doctest/doctest.h>
#include "test_out.hpp"
#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace crackle;
using namespace crackle::sweep;

namespace {

fs::path fresh_dir(const std::string& name) { return test::fresh_test_dir("sweep/" + name); }

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::size_t count_lines(const fs::path& p) {
    const std::string t = slurp(p);
    return static_cast<std::size_t>(std::count(t.begin(), t.end(), '\n'));
}

Case fake(const std::string& id, double x, const std::string& mode = "ok", const fs::path& counter = {}) {
    Case c{id, CRACKLE_SWEEP_FAKE_CASE, {"--out", "{out}", "--x", std::to_string(x), "--mode", mode}};
    if (!counter.empty()) c.args.insert(c.args.end(), {"--counter", counter.string()});
    return c;
}

Options quiet(unsigned workers) {
    Options o;
    o.workers = workers;
    return o;
}

}  // namespace

TEST_CASE("a summary is finished only when it is a flat object with complete: true; values keep their text") {
    const auto s = parse_summary(R"({"x": 1e-05, "n": 42, "name": "a,b", "ok": false, "v": null, "complete": true})");
    CHECK(s.complete);
    REQUIRE(s.values.size() == 6);
    CHECK(s.values[0] == std::pair<std::string, std::string>{"x", "1e-05"});  // not reformatted
    CHECK(s.values[1].second == "42");
    CHECK(s.values[2].second == "a,b");
    CHECK(s.values[3].second == "false");
    CHECK(s.values[4].second == "null");

    CHECK_FALSE(parse_summary(R"({"x": 1})").complete);
    CHECK_FALSE(parse_summary(R"({"x": 1, "complete": false})").complete);
    CHECK_FALSE(parse_summary(R"({"x": 1, "complete": "true"})").complete);
    const auto truncated = parse_summary("{\n  \"x\": 1,\n  \"squ");
    CHECK_FALSE(truncated.complete);
    CHECK(truncated.problem.find("unparsable") != std::string::npos);
    const auto nested = parse_summary(R"({"x": [1, 2], "complete": true})");
    CHECK_FALSE(nested.complete);
    CHECK(nested.problem.find("not flat") != std::string::npos);
    CHECK_FALSE(parse_summary("").complete);
    CHECK(read_summary(fresh_dir("no_summary")).problem == "no summary.json");
}

TEST_CASE("cases are checked when added, naming the case and what is wrong") {
    Sweep s{fresh_dir("validation")};
    CHECK_THROWS_AS(s.add({"", "prog", {"{out}"}}), InvalidArgument);
    CHECK_THROWS_WITH_AS(s.add({"a/b", "prog", {"{out}"}}), doctest::Contains("a/b"), InvalidArgument);
    CHECK_THROWS_AS(s.add({"..", "prog", {"{out}"}}), InvalidArgument);
    CHECK_THROWS_WITH_AS(s.add({"table.csv", "prog", {"{out}"}}), doctest::Contains("writes a file"), InvalidArgument);
    CHECK_THROWS_WITH_AS(s.add({"c1", "prog", {"--out", "x"}}), doctest::Contains("{out}"), InvalidArgument);
    CHECK_THROWS_AS(s.add({"c1", "", {"{out}"}}), InvalidArgument);
    s.add({"c1", "prog", {"--out={out}/sub"}});
    CHECK_THROWS_WITH_AS(s.add({"c1", "prog", {"{out}"}}), doctest::Contains("twice"), InvalidArgument);
    CHECK(expand_args(s.cases()[0], "/d")[0] == "--out=/d/sub");
    CHECK_THROWS_AS(Sweep{""}, InvalidArgument);
    CHECK_THROWS_AS(run(Sweep{fresh_dir("empty")}), InvalidArgument);

    const auto blocker = fresh_dir("blocked") / "file";
    std::ofstream(blocker) << "a file where the sweep folder should go";
    Sweep blocked{blocker / "sweep"};
    blocked.add({"c1", CRACKLE_SWEEP_FAKE_CASE, {"--out", "{out}"}});
    CHECK_THROWS_WITH(run(blocked), doctest::Contains("blocked/file"));

    Sweep ok{fresh_dir("bad_columns")};
    ok.add({"c1", CRACKLE_SWEEP_FAKE_CASE, {"--out", "{out}"}});
    Options twice;
    twice.columns = {"x", "x"};
    CHECK_THROWS_WITH_AS(run(ok, twice), doctest::Contains("'x' is named twice"), InvalidArgument);
    twice.columns = {"case"};
    CHECK_THROWS_AS(run(ok, twice), InvalidArgument);

    Sweep missing{fresh_dir("missing_program")};
    missing.add({"c1", "/nonexistent/prog", {"{out}"}});
    CHECK_THROWS_WITH_AS(run(missing), doctest::Contains("/nonexistent/prog"), InvalidArgument);
}

TEST_CASE("the local pool runs every case and the table holds their summaries in the sweep's order") {
    const auto dir = fresh_dir("pool");
    Sweep s{dir};
    for (int i : {5, 1, 4, 2, 3}) s.add(fake("c" + std::to_string(i), i));
    const Report rep = run(s, quiet(2));
    CHECK(rep.ok());
    CHECK(rep.exit_code() == 0);
    CHECK(rep.ran == 5);
    CHECK(rep.skipped == 0);
    CHECK(rep.workers == 2);
    for (const auto& r : rep.cases) CHECK(r.state == CaseState::done);
    CHECK(fs::exists(dir / "c5" / "log.txt"));
    CHECK(slurp(dir / "c5" / "log.txt").find("fake case x=5") != std::string::npos);

    const std::string table = slurp(dir / "table.csv");
    // x, square and tenth as the case wrote them (shortest round trip), wall_s and complete kept out.
    CHECK(table == "case,x,square,label,tenth\n"
                   "c5,5,25,x=5.000000,0.5\n"
                   "c1,1,1,x=1.000000,0.1\n"
                   "c4,4,16,x=4.000000,0.4\n"
                   "c2,2,4,x=2.000000,0.2\n"
                   "c3,3,9,x=3.000000,0.3\n");
    const std::string timings = slurp(dir / "timings.csv");
    CHECK(timings.starts_with("case,state,runner_wall_s,rank,wall_s\nc5,done,"));
    CHECK(count_lines(dir / "failures.csv") == 1);  // header only

    Options named = quiet(1);
    named.columns = {"square", "missing"};
    CHECK(table_csv(rep.cases, named).starts_with("case,square,missing\nc5,25,\n"));
}

TEST_CASE("a failing, crashing or summary-less case is reported with its error and the others complete") {
    const auto dir = fresh_dir("failures");
    Sweep s{dir};
    s.add(fake("ok1", 1));
    s.add(fake("exit3", 2, "fail"));
    s.add(fake("crash", 3, "abort"));
    s.add(fake("incomplete", 4, "incomplete"));
    s.add(fake("nosummary", 5, "no-summary"));
    s.add(fake("truncated", 6, "truncated"));
    s.add(fake("ok2", 7));
    const Report rep = run(s, quiet(2));
    CHECK_FALSE(rep.ok());
    CHECK(rep.exit_code() != 0);
    CHECK(rep.failed == 5);
    CHECK(rep.cases[0].state == CaseState::done);
    CHECK(rep.cases[6].state == CaseState::done);

    const auto& exit3 = rep.cases[1];
    CHECK(exit3.state == CaseState::failed);
    CHECK(exit3.exit_code == 3);
    CHECK(exit3.error == "exit code 3");
    REQUIRE_FALSE(exit3.log_tail.empty());
    CHECK(exit3.log_tail.back() == "fake failure: x=2 is out of range");
    CHECK(rep.cases[2].signal == 6);
    CHECK(rep.cases[2].error.find("signal 6") != std::string::npos);
    CHECK(rep.cases[3].error.find("\"complete\": true is missing") != std::string::npos);
    CHECK(rep.cases[4].error.find("no summary.json") != std::string::npos);
    CHECK(rep.cases[5].error.find("unparsable") != std::string::npos);

    CHECK(count_lines(dir / "failures.csv") == 6);
    CHECK(slurp(dir / "failures.csv").find("crash,0,6,") != std::string::npos);
    const auto status = nlohmann::json::parse(slurp(dir / "sweep_status.json"));
    CHECK(status.at("failed") == 5);
    CHECK(status.at("complete") == false);
    CHECK(status.at("failures").size() == 5);
    CHECK(status.at("failures")[0].at("case") == "exit3");
    // Failed cases keep their row, empty.
    CHECK(slurp(dir / "table.csv").find("\nexit3,,,,\n") != std::string::npos);
}

TEST_CASE("a rerun skips finished cases and reruns truncated, incomplete and failed ones") {
    const auto dir = fresh_dir("resume");
    const auto counter = dir / "runs.txt";
    Sweep s{dir / "sweep"};
    for (int i = 1; i <= 5; ++i) s.add(fake("c" + std::to_string(i), i, "ok", counter));
    const Report first = run(s, quiet(2));
    REQUIRE(first.ok());
    REQUIRE(count_lines(counter) == 5);
    const std::string table = slurp(dir / "sweep" / "table.csv");

    // A job killed mid-write, a case that never finished, and a stale file from before.
    std::ofstream(dir / "sweep" / "c2" / "summary.json", std::ios::trunc) << "{\n  \"x\": 2,\n  \"squ";
    fs::remove(dir / "sweep" / "c4" / "summary.json");
    std::ofstream(dir / "sweep" / "c4" / "stale.vtp") << "old";
    std::ofstream(dir / "sweep" / "c4" / "checkpoint.bin") << "state";  // kept: the case judges it
    const auto untouched = fs::last_write_time(dir / "sweep" / "c1" / "summary.json");

    std::vector<std::string> progress;
    Options o = quiet(2);
    o.keep_on_rerun = {"checkpoint.bin"};
    o.on_progress = [&](const ProgressEvent& e) { progress.push_back(progress_line(e)); };
    const Report second = run(s, o);
    CHECK(second.ok());
    CHECK(second.skipped == 3);
    CHECK(second.ran == 2);
    CHECK(count_lines(counter) == 7);
    CHECK(slurp(counter).find("c2") != std::string::npos);
    CHECK(second.cases[0].state == CaseState::skipped);
    CHECK(second.cases[1].state == CaseState::done);
    CHECK(fs::last_write_time(dir / "sweep" / "c1" / "summary.json") == untouched);
    CHECK_FALSE(fs::exists(dir / "sweep" / "c4" / "stale.vtp"));  // folder cleared before the rerun
    CHECK(slurp(dir / "sweep" / "c4" / "checkpoint.bin") == "state");
    CHECK(slurp(dir / "sweep" / "table.csv") == table);
    REQUIRE(progress.size() == 2);
    CHECK(progress[0].starts_with("[sweep] 1/2  c"));
    CHECK(progress[1].starts_with("[sweep] 2/2  c"));
    CHECK(progress[0].find("ETA") != std::string::npos);
    CHECK(progress[1].find("ETA") == std::string::npos);

    const Report third = run(s, quiet(2));  // nothing left to do
    CHECK(third.skipped == 5);
    CHECK(count_lines(counter) == 7);
    CHECK(slurp(dir / "sweep" / "table.csv") == table);
}

TEST_CASE("one worker and two workers write byte-identical tables") {
    const auto dir = fresh_dir("identical");
    auto make = [&](const std::string& name) {
        Sweep s{dir / name};
        for (int i = 0; i < 6; ++i) {
            Case c = fake("k" + std::to_string(i), 0.1 * (6 - i) + 1e-7, i == 3 ? "fail" : "ok");
            c.args.insert(c.args.end(), {"--sleep-ms", std::to_string(40 * ((i * 7) % 4))});  // finish out of order
            s.add(std::move(c));
        }
        return s;
    };
    const Report one = run(make("w1"), quiet(1));
    const Report two = run(make("w2"), quiet(2));
    CHECK(one.failed == 1);
    CHECK(two.failed == 1);
    const std::string t1 = slurp(dir / "w1" / "table.csv");
    CHECK(t1.size() > 100);
    CHECK(t1 == slurp(dir / "w2" / "table.csv"));
}

TEST_CASE("progress lines and ETA follow the cases run") {
    CaseResult r;
    r.id = "c63_s2";
    r.state = CaseState::done;
    r.wall_s = 12.34;
    CHECK(progress_line({3, 10, r, 30.0, 70.0}) == "[sweep] 3/10  c63_s2  done  12 s  ETA 1 min 10 s");
    r.wall_s = 0.42;
    r.state = CaseState::failed;
    r.error = "exit code 3";
    CHECK(progress_line({10, 10, r, 30.0, 0.0}) == "[sweep] 10/10  c63_s2  FAILED (exit code 3)  0.4 s");
    // The reason a case failed is the last lines of its log, printed under it by the parent.
    r.log_tail = {"step 1", "", "c63_s2: error: --sigma0 1e+300: too large", ""};
    CHECK(progress_line({10, 10, r, 30.0, 0.0}, 1) ==
          "[sweep] 10/10  c63_s2  FAILED (exit code 3)  0.4 s\n    c63_s2: error: --sigma0 1e+300: too large");
}

TEST_CASE("a case that says it is complete with a null value is failed unless the key may be empty") {
    const auto dir = fresh_dir("null_value");
    Sweep s{dir};
    s.add(fake("nan", 1, "nan"));
    const auto rep = run(s, quiet(1));
    REQUIRE(rep.cases.size() == 1);
    CHECK(rep.cases[0].state == CaseState::failed);
    CHECK(rep.cases[0].error.find("no finite value for 'square'") != std::string::npos);
    Options allowed = quiet(1);
    allowed.may_be_empty = {"square"};
    CHECK(run(s, allowed).cases[0].state == CaseState::skipped);  // finished: its null is allowed
    CHECK(run(s, quiet(1)).cases[0].state == CaseState::failed);   // not skipped where it is not
}

TEST_CASE("a case folder another live run holds is not cleared or run again; the case fails naming the pid") {
    const auto dir = fresh_dir("case_in_use");
    Sweep s{dir};
    s.add(fake("busy", 1)).add(fake("free", 2));
    fs::create_directories(dir / "busy");
    std::ofstream(dir / "busy" / "mine.txt") << "still being written\n";
    const io::RunLock other(dir / "busy", "pid 777\nprogram an orphan\n");  // a case left running
    const auto rep = run(s, quiet(2));
    CHECK(rep.failed == 1);
    CHECK(rep.cases[0].error.find("pid 777") != std::string::npos);
    CHECK(fs::exists(dir / "busy" / "mine.txt"));
    CHECK(rep.cases[1].state == CaseState::done);
    CHECK_FALSE(fs::exists(dir / "free" / "RUNNING"));  // a finished case's marker is gone
}

TEST_CASE("SIGTERM to the sweep is passed to the cases in flight; the rest do not start; the report says why") {
    const auto dir = fresh_dir("interrupted");
    Sweep s{dir};
    for (int i = 0; i < 4; ++i) {
        Case c = fake(fmt::format("slow{}", i), i);
        c.args.insert(c.args.end(), {"--sleep-ms", "20000"});
        s.add(c);
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::thread killer([] {
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
        kill(getpid(), SIGTERM);
    });
    const auto rep = run(s, quiet(2));
    killer.join();
    const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CHECK(took < 10.0);  // the cases were stopped, not waited for
    CHECK_FALSE(rep.ok());
    CHECK(rep.interrupted.find("signal 15") != std::string::npos);
    REQUIRE(rep.cases.size() == 4);
    CHECK(rep.cases[0].signal == SIGTERM);  // the fake case has no handler: the signal ends it
    CHECK(rep.cases[1].signal == SIGTERM);
    CHECK(rep.cases[2].error.find("not started") != std::string::npos);
    CHECK(rep.cases[3].id == "slow3");
    CHECK(slurp(dir / "sweep_status.json").find("\"interrupted\"") != std::string::npos);
    crackle::sweep::detail::stop_count = 0;  // the test process goes on as if no signal came
}

TEST_CASE("a case process dies with its sweep (PR_SET_PDEATHSIG), however the sweep dies") {
    const auto dir = fresh_dir("orphan");
    const auto pid_file = dir / "child.pid";
    const pid_t sweep_pid = fork();
    REQUIRE(sweep_pid >= 0);
    if (sweep_pid == 0) {  // a sweep process that starts a long case, then is killed
        ChildProcess child("sleep", {"60"}, dir / "log.txt", child_environment({}));
        std::ofstream(pid_file) << child.pid() << "\n";
        std::this_thread::sleep_for(std::chrono::seconds(60));
        _exit(0);
    }
    for (int i = 0; i < 200 && !fs::exists(pid_file); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const pid_t case_pid = std::stoi(slurp(pid_file));
    kill(sweep_pid, SIGKILL);
    int st = 0;
    waitpid(sweep_pid, &st, 0);
    // Gone, or a zombie waiting for whoever adopted it: not running on.
    auto running = [&] {
        std::ifstream stat(fmt::format("/proc/{}/stat", case_pid));
        std::string pid, name, state;
        return stat >> pid >> name >> state && state != "Z" && state != "X";
    };
    for (int i = 0; i < 100 && running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    CHECK_FALSE(running());
}

TEST_CASE("cases get OMP_NUM_THREADS for their share of the cores and no MPI launcher variables") {
    const auto dir = fresh_dir("environment");
    ::setenv("OMPI_COMM_WORLD_RANK", "0", 1);  // as if this driver ran under mpirun
    Sweep s{dir};
    Case c = fake("env", 1);
    c.args.insert(c.args.end(), {"--report-env", "1"});
    s.add(c);
    Options o = quiet(1);
    o.threads_per_case = 3;
    const Report rep = run(s, o);
    ::unsetenv("OMPI_COMM_WORLD_RANK");
    REQUIRE(rep.ok());
    const std::string table = slurp(dir / "table.csv");
    CHECK(table.find(",3,false\n") != std::string::npos);  // omp_num_threads=3, saw_ompi_variable=false
    CHECK(is_launcher_variable("PMIX_RANK=1"));
    CHECK_FALSE(is_launcher_variable("PATH=/bin"));
}

TEST_CASE("launched as several ranks without a way to share the work, the sweep refuses") {
    Sweep s{fresh_dir("refuse_ranks")};
    s.add(fake("c1", 1));
    ::setenv("OMPI_COMM_WORLD_SIZE", "2", 1);
    Options o = quiet(1);
    o.use_mpi = false;
    CHECK_THROWS_WITH_AS(run(s, o), doctest::Contains("launched as 2 ranks"), InvalidArgument);
    ::unsetenv("OMPI_COMM_WORLD_SIZE");
}

TEST_CASE("a program can be its own case through the hidden flag") {
    const Case c = self_case("s1", {"--seed", "1", "--out", "{out}"});
    CHECK(c.program == self_executable());
    REQUIRE(c.args.size() == 5);
    CHECK(c.args[0] == case_flag);
    const char* argv[] = {"prog", "--crackle-sweep-case", "--seed", "1"};
    const auto args = case_invocation(4, argv);
    REQUIRE(args.has_value());
    CHECK(*args == std::vector<std::string>{"--seed", "1"});
    const char* driver[] = {"prog", "--seed", "1"};
    CHECK_FALSE(case_invocation(3, driver).has_value());
    CHECK_FALSE(case_invocation(1, driver).has_value());
}
