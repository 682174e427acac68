#include "capsim/core/error.hpp"
#include "capsim/coupler/case_config.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using capsim::coupler::parse_case;
using capsim::coupler::read_case_file;

TEST_CASE("a complete case file sets every section") {
    const auto c = parse_case(R"(
[case]
name = "oblate-test"
[capsule]
shape = "oblate"
aspect_ratio = 0.6666666666666666
law = "skalak"
C = 100
G = 0.2
mesh_base = "octahedron"
mesh_level = 5
keep_volume = true
[flow]
Re = 0.05
kt_end = 20
box = 10
[numerics]
radius = 12
tau = 1.0
integrator = "adams-bashforth-2"
kernel = "peskin4"
[output]
diagnostics_every = 5
surface_every_kt = 1.0
[transport]
kind = "tcp"
port = 5600
receive_timeout = 10
[membrane]
command = "python3 my_membrane.py"
)",
                              "cases/x.toml");
    CHECK(c.name == "oblate-test");
    CHECK(c.capsule.shape == "oblate");
    CHECK(c.capsule.aspect_ratio == Approx(2.0 / 3.0));
    CHECK(c.capsule.C == 100.0); // an integer is accepted for a number
    CHECK(c.capsule.mesh_level == 5);
    CHECK(c.numerics.radius == 12.0);
    CHECK(c.numerics.integrator == "adams-bashforth-2");
    CHECK(c.numerics.kernel == "peskin4");
    CHECK(c.capsule.keep_volume);
    CHECK(c.output.diagnostics_every == 5);
    CHECK(c.transport.kind == "tcp");
    CHECK(c.transport.port == 5600);
    CHECK(c.membrane.command == "python3 my_membrane.py");
    CHECK(c.fluid.command.empty());
}

TEST_CASE("defaults apply and the name defaults to the file's stem") {
    const auto c = parse_case("[capsule]\nG = 0.05\n", "cases/sphere-nh-G0.05.toml");
    CHECK(c.name == "sphere-nh-G0.05");
    CHECK(c.numerics.kernel == "cosine4"); // the paper's (eq. 6)
    CHECK_FALSE(c.capsule.keep_volume);
    CHECK(c.capsule.law == "neo-hookean");
    CHECK(c.transport.kind == "ipc");
    CHECK(c.transport.receive_timeout == 30.0);
}

TEST_CASE("the defaults are the default case, cases/default.toml") {
    const auto file = read_case_file(CAPSIM_SOURCE_DIR "/cases/default.toml");
    CHECK(capsim::coupler::differing_keys(file, capsim::coupler::CaseConfig{}) == std::vector<std::string>{});
    // A case that sets one key runs the default case with that key changed: two grids, Re 0.1.
    const auto one_key = parse_case("[capsule]\nG = 0.1\n", "g.toml");
    CHECK(capsim::coupler::differing_keys(one_key, file) == std::vector<std::string>{"capsule.G"});
}

TEST_CASE("a Skalak membrane without C is refused, naming the key, the file and the range") {
    CHECK_THROWS_WITH(
        parse_case("[capsule]\nG = 0.1\nlaw = \"skalak\"\n", "sk.toml"),
        Catch::Contains("case file sk.toml: 1 problem\n  line 3: capsule.law = \"skalak\" needs "
                        "'capsule.C'") &&
            Catch::Contains("(allowed: [0, 100000])"));
    CHECK(parse_case("[capsule]\nlaw = \"skalak\"\nC = 0\n", "sk.toml").capsule.law == "skalak");
}

TEST_CASE("a case file that sets nothing, or is too large to be one, is refused") {
    CHECK_THROWS_WITH(parse_case("", "e.toml"), Catch::Contains("case file e.toml sets nothing"));
    CHECK_THROWS_WITH(parse_case("# a comment\n\n", "e.toml"), Catch::Contains("sets nothing"));
    const auto big = std::filesystem::temp_directory_path() / "capsim-test-big-case.toml";
    {
        std::ofstream out(big);
        out << "[capsule]\nG = 0.05\n" << std::string(1 << 20, '#') << "\n";
    }
    CHECK_THROWS_WITH(read_case_file(big.string()), Catch::Contains("a case file is at most 1048576"));
    std::filesystem::remove(big);
}

TEST_CASE("an unknown key is refused with the file, the line and the closest key") {
    CHECK_THROWS_WITH(
        parse_case("[capsule]\nG = 0.1\nlwa = \"skalak\"\n", "c.toml"),
        Catch::Contains("case file c.toml: 1 problem\n  line 3: unknown key 'capsule.lwa'; did you "
                        "mean 'capsule.law'?") &&
            Catch::Contains("keys of [capsule]: shape, aspect_ratio, law, C, G"));
}

TEST_CASE("a key in the wrong table says where it belongs") {
    CHECK_THROWS_WITH(parse_case("[flow]\nG = 0.1\n", "c.toml"),
                      Catch::Contains("line 2: unknown key 'flow.G'") &&
                          Catch::Contains("'G' belongs in [capsule]"));
    CHECK_THROWS_WITH(parse_case("tau = 1.0\n", "c.toml"),
                      Catch::Contains("line 1: key 'tau' outside any table; did you mean 'numerics.tau'"));
    CHECK_THROWS_WITH(parse_case("[capsul]\nG = 0.1\n", "c.toml"),
                      Catch::Contains("unknown table 'capsul'; did you mean 'capsule'?"));
}

TEST_CASE("a wrong type is refused with the expected type") {
    CHECK_THROWS_WITH(parse_case("[capsule]\nG = \"0.1\"\n", "c.toml"),
                      Catch::Contains("line 2: 'capsule.G' must be a number, not string"));
    CHECK_THROWS_WITH(parse_case("[capsule]\nmesh_level = 3.5\n", "c.toml"),
                      Catch::Contains("'capsule.mesh_level' must be an integer, not floating"));
    CHECK_THROWS_WITH(parse_case("[capsule]\nkeep_volume = 1\n", "c.toml"),
                      Catch::Contains("'capsule.keep_volume' must be true or false, not integer"));
}

TEST_CASE("an out-of-range value is refused with the allowed range") {
    CHECK_THROWS_WITH(parse_case("[numerics]\ntau = 0.5\n", "c.toml"),
                      Catch::Contains("line 2: 'numerics.tau' = 0.5 is out of range; allowed: (0.5, 10]"));
    CHECK_THROWS_WITH(parse_case("[capsule]\nG = -1\n", "c.toml"),
                      Catch::Contains("'capsule.G' = -1 is out of range; allowed: (0, 10]"));
    CHECK_THROWS_WITH(parse_case("[flow]\nRe = nan\n", "c.toml"),
                      Catch::Contains("'flow.Re' must be finite"));
}

TEST_CASE("an unknown choice is refused with the closest and the allowed values") {
    CHECK_THROWS_WITH(
        parse_case("[capsule]\nlaw = \"skalac\"\n", "c.toml"),
        Catch::Contains("'capsule.law': unknown value 'skalac'; did you mean 'skalak'? allowed: "
                        "neo-hookean, neo-hookean-bb, skalak"));
    CHECK_THROWS_WITH(parse_case("[numerics]\nkernel = \"cosine\"\n", "c.toml"),
                      Catch::Contains("'numerics.kernel': unknown value 'cosine'; did you mean 'cosine4'? "
                                      "allowed: cosine4, peskin4, roma3"));
}

TEST_CASE("every problem is reported at once, in line order") {
    try {
        parse_case("[numerics]\ntau = 0.1\n[capsule]\nG = 20\nfoo = 1\n", "c.toml");
        FAIL("accepted");
    } catch (const capsim::Error& e) {
        const std::string what = e.what();
        CHECK_THAT(what, Catch::Contains("3 problems"));
        CHECK(what.find("line 2") < what.find("line 4"));
        CHECK(what.find("line 4") < what.find("line 5"));
    }
}

TEST_CASE("inconsistent combinations are refused") {
    CHECK_THROWS_WITH(parse_case("[capsule]\naspect_ratio = 0.5\n", "c.toml"),
                      Catch::Contains("'capsule.aspect_ratio' = 0.5 needs capsule.shape = \"oblate\""));
    CHECK_THROWS_WITH(parse_case("[capsule]\nC = 10\n", "c.toml"),
                      Catch::Contains("'capsule.C' applies to law = \"skalak\" only"));
    CHECK_THROWS_WITH(parse_case("[capsule]\nshape = \"mesh\"\n", "c.toml"),
                      Catch::Contains("needs 'capsule.mesh_file'"));
}

TEST_CASE("a relative capsule.mesh_file is read from the case file's folder, not the working folder") {
    const std::string mesh = "[capsule]\nshape = \"mesh\"\nmesh_file = \"meshes/cap.off\"\n";
    CHECK(parse_case(mesh, "/data/cases/c.toml").capsule.mesh_file == "/data/cases/meshes/cap.off");
    CHECK(parse_case(mesh, "cases/c.toml").capsule.mesh_file == "cases/meshes/cap.off");
    CHECK(parse_case(mesh, "c.toml").capsule.mesh_file == "meshes/cap.off");
    // A restart reads the copy RUN/case.toml against the folder of the case it was started from.
    CHECK(parse_case(mesh, "/runs/r/case.toml", "/data/cases").capsule.mesh_file ==
          "/data/cases/meshes/cap.off");
    const std::string absolute = "[capsule]\nshape = \"mesh\"\nmesh_file = \"/m/cap.off\"\n";
    CHECK(parse_case(absolute, "/data/cases/c.toml").capsule.mesh_file == "/m/cap.off");
    const std::string up = "[capsule]\nshape = \"mesh\"\nmesh_file = \"../m/cap.off\"\n";
    CHECK(parse_case(up, "/data/cases/c.toml").capsule.mesh_file == "/data/m/cap.off");
}

TEST_CASE("a TOML syntax error names the file") {
    CHECK_THROWS_WITH(parse_case("[capsule\nG = 1\n", "bad.toml"),
                      Catch::Contains("case file bad.toml is not valid TOML"));
}

TEST_CASE("nesting deeper than 32 levels is refused before parsing, naming the file and the line") {
    // Built with append: GCC 12 at -O3 reports a false -Wrestrict for "text" + std::string(...).
    std::string arrays = "[capsule]\n# [[[[ in a comment\nG = ";
    arrays.append(6000, '[').append(6000, ']').append("\n");
    CHECK_THROWS_WITH(parse_case(arrays, "deep.toml"),
                      Catch::Contains("case file deep.toml: line 3: arrays and inline tables nested more "
                                      "than 32 levels deep"));
    std::string tables = "[flow]\nRe = 0.1\n[capsule]\nG = ";
    for (int i = 0; i < 5000; ++i) {
        tables.append("{a = ");
    }
    tables.append("1").append(5000, '}').append("\n");
    CHECK_THROWS_WITH(parse_case(tables, "t.toml"),
                      Catch::Contains("t.toml: line 4: arrays and inline tables"));
    // 32 levels pass the check and reach the parser (which refuses the value's type); brackets in strings
    // and comments do not count, and the lines of a multi-line string do.
    std::string deepest = "[capsule]\nG = ";
    deepest.append(32, '[').append(32, ']').append("\n");
    CHECK_THROWS_WITH(parse_case(deepest, "ok.toml"), Catch::Contains("'capsule.G' must be a number"));
    std::string quoted = "[case]\nname = \"";
    quoted.append(40, '[').append("\\\"\"\n[membrane]\ncommand = '''\n").append(40, '{');
    quoted.append("\n'''\n# ").append(40, '[').append("\n[capsule]\nG = 0.2\n");
    CHECK(parse_case(quoted, "q.toml").capsule.G == 0.2);
    quoted.append("C = ").append(33, '[').append("\n");
    CHECK_THROWS_WITH(parse_case(quoted, "q.toml"),
                      Catch::Contains("q.toml: line 10: arrays and inline tables nested more than 32"));
}

TEST_CASE("the reference lists every key with its default and range") {
    const std::string ref = capsim::coupler::case_reference();
    CHECK_THAT(ref, Catch::Contains("| `numerics.tau` | number | `1` | (0.5, 10] |"));
    CHECK_THAT(
        ref,
        Catch::Contains(
            "| `capsule.law` | string | `\"neo-hookean\"` | neo-hookean \\| neo-hookean-bb \\| skalak |"));
}

TEST_CASE("a participant's command is split into words as a shell would, with nothing expanded") {
    using capsim::coupler::command_words;
    using V = std::vector<std::string>;
    CHECK(command_words("") == V{});
    CHECK(command_words("  python3   membrane.py  ") == V{"python3", "membrane.py"});
    CHECK(command_words("python3 '/my runs/m.py' --x \"a \\\"b\\\" c\"") ==
          V{"python3", "/my runs/m.py", "--x", "a \"b\" c"});
    CHECK(command_words("a\\ b $(rm -rf x); y | z > f") ==
          V{"a b", "$(rm", "-rf", "x);", "y", "|", "z", ">", "f"});
    CHECK(command_words("pre'quoted part'post") == V{"prequoted partpost"});
    CHECK_THROWS_WITH(command_words("python3 'open"), Catch::Contains("unterminated '"));
    CHECK_THROWS_WITH(command_words("python3 \"open"), Catch::Contains("unterminated \""));
    CHECK_THROWS_WITH(command_words("python3 \\"), Catch::Contains("ends in a backslash"));
}

TEST_CASE("case-file text that is not valid UTF-8 is echoed escaped as \\xNN, never raw") {
    const auto refused = [](const std::string& text) {
        try {
            (void)parse_case(text, "bad-utf8.toml");
        } catch (const capsim::Error& e) {
            return std::string(e.what());
        }
        FAIL("accepted: " << text);
        return std::string();
    };
    const auto raw_bytes = [](const std::string& text) {
        return std::any_of(text.begin(), text.end(),
                           [](char c) { return static_cast<unsigned char>(c) >= 0x80; });
    };
    // A quoted key holding a lone 0xFF and a cut two-byte sequence; a bare key with 0xC3 0x28.
    for (const std::string& text :
         {std::string("[capsule]\n\"G\xff\xc3\" = 1\n"), std::string("[capsule]\nG\xc3\x28 = 1\n")}) {
        const std::string message = refused(text);
        INFO(message);
        CHECK(message.find("bad-utf8.toml") != std::string::npos);
        CHECK((message.find("\\xFF") != std::string::npos || message.find("\\xC3") != std::string::npos));
        CHECK_FALSE(raw_bytes(message));
    }
    // Valid UTF-8 stays as it is: an unknown key named in Greek.
    const std::string greek = refused("[capsule]\n\"\xce\xb8\" = 1\n");
    CHECK(greek.find("unknown key 'capsule.\xce\xb8'") != std::string::npos);
}
