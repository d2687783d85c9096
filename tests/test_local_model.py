"""The bundled local model, in-process and behind llama.cpp's OpenAI-compatible server."""

import json
import os
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from qplan.core.errors import MissingDependencyError, UsageError
from qplan.llm.client import LLMClient, LLMSettings
from qplan.llm.local import bundled_path, few_shot_prompt
from tests.ports import free_ports

MSG = [{"role": "system", "content": "You move blocks."},
       {"role": "user", "content": "Block a is on the table. Which action picks it up? End with 'Action: <action>'."}]


def test_few_shot_prompt_lays_out_turns_and_leaves_the_answer_open():
    prompt = few_shot_prompt(MSG + [{"role": "assistant", "content": "Action: pick-up(a)"},
                                    {"role": "user", "content": "And now?"}])
    assert prompt.count("### Task") == 3  # the worked example and two turns
    assert "Action: pick-up(a)" in prompt and prompt.endswith("And now?\n### Answer\n")


@pytest.mark.slow
def test_bundled_model_generates_through_the_client():
    client = LLMClient(LLMSettings(cache="off"), run_id="local-smoke")
    done = client.complete(MSG, "local/gemma3-270m", temperature=0.0, seed=0, max_tokens=12)
    assert done.text.strip()
    assert done.prompt_tokens > 20 and 0 < done.completion_tokens <= 12
    assert done.cost_usd is None and not done.cached
    again = client.complete(MSG, f"local/{bundled_path()}", temperature=0.0, seed=0, max_tokens=12)
    assert again.text == done.text  # same weights, greedy decoding
    assert len(client.store.calls(run_id="local-smoke")) == 2


@pytest.mark.slow
def test_a_reply_does_not_depend_on_the_call_before_it():
    # Two prompts a planner sent, sharing their first ~300 tokens. llama.cpp reusing the shared
    # start of the earlier prompt gave the second another reply than a fresh model gives it.
    prompts = json.loads((Path(__file__).parent / "data" / "local_model_prompts.json").read_text())
    from qplan.llm.local import LocalModel

    model = LocalModel(bundled_path(), threads=1)
    # The prompt (batch) threads follow the thread count too: llama-cpp-python would give them
    # every core, and their spinning cost up to twice the CPU time of one thread.
    params = model._llama.context_params
    assert params.n_threads == params.n_threads_batch == 1
    try:
        alone = model.complete_prompt(prompts["second"], 0.0, 12, None, 0)
        model.complete_prompt(prompts["first"], 0.0, 12, None, 0)
        after = model.complete_prompt(prompts["second"], 0.0, 12, None, 0)
    finally:
        model.close()
    assert after == alone


@pytest.mark.parametrize("policy", [None, "ACTIVE"])
def test_llama_threads_sleep_while_they_wait_unless_the_user_says_otherwise(policy, tmp_path):
    pytest.importorskip("llama_cpp", reason="llama-cpp-python is not installed (the 'local' extra)")
    # libgomp prints the settings it read when it loads; GOMP_SPINCOUNT 0 is a wait without spinning.
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OMP_", "GOMP_"))}
    env["OMP_DISPLAY_ENV"] = "VERBOSE"
    if policy:
        env["OMP_WAIT_POLICY"] = policy
    script = ("import sys; from pathlib import Path; from qplan.llm.local import LocalModel\n"
              "try:\n    LocalModel(Path(sys.argv[1]), threads=1)\nexcept Exception:\n    pass\n")
    done = subprocess.run([sys.executable, "-c", script, str(tmp_path / "absent.gguf")], capture_output=True,
                          text=True, env=env, timeout=120)
    spin = [line.strip() for line in done.stderr.splitlines() if "GOMP_SPINCOUNT" in line]
    assert spin, done.stderr[-2000:]
    assert (spin[0] == "GOMP_SPINCOUNT = '0'") == (policy is None), spin


def test_missing_extra_says_how_to_install(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "llama_cpp", None)
    fake_weights = tmp_path / "x.gguf"
    fake_weights.write_bytes(b"GGUF")
    with pytest.raises(MissingDependencyError, match=r"pip install 'qplan\[local\]'"):
        LLMClient(LLMSettings(cache="off")).complete(MSG, f"local/{fake_weights}")


def test_local_model_name_must_be_bundled_or_a_gguf_file(tmp_path):
    with pytest.raises(UsageError, match="expected gemma3-270m or the path of a .gguf file"):
        LLMClient(LLMSettings(cache="off")).complete(MSG, f"local/{tmp_path}/nothing.bin")


@pytest.mark.slow
def test_llama_cpp_server_through_litellm_records_usage(monkeypatch):
    port, = free_ports(1)
    server = subprocess.Popen(
        [sys.executable, "-m", "llama_cpp.server", "--host", "127.0.0.1", "--port", str(port),
         "--model", str(bundled_path()), "--n_ctx", "2048", "--n_threads", "1",
         "--n_threads_batch", "1"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        base = f"http://127.0.0.1:{port}/v1"
        deadline = time.time() + 90
        while True:
            try:
                urllib.request.urlopen(base + "/models", timeout=2).read()
                break
            except OSError:
                if time.time() > deadline or server.poll() is not None:
                    pytest.fail("llama.cpp server did not come up")
                time.sleep(0.5)
        monkeypatch.setenv("OPENAI_API_KEY", "sk-local-test-only")
        client = LLMClient(LLMSettings(cache="on", api_base=base), run_id="server")
        done = client.complete(MSG, "openai/gemma3", temperature=0.0, max_tokens=8, seed=0)
        assert done.prompt_tokens > 0 and done.completion_tokens > 0
        row = client.store.calls(run_id="server")[0]
        assert row.params["api_base"] == base and row.prompt_tokens == done.prompt_tokens
        assert "sk-local-test-only" not in str(row.__dict__)
    finally:
        os.kill(server.pid, 15)
        server.wait(timeout=30)
    assert server.returncode is not None
