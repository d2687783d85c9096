"""Keeping API keys out of messages, logs, cache rows, traces and results.

Every text qplan stores or prints about a model call goes through ``redact``: the values of
provider key variables (the known names and anything named like a key), keys a run was given
directly (``remember``), and strings shaped like well-known key formats.
"""

from __future__ import annotations

import os
import re
import threading

_KEY_NAMES = re.compile(r"(API_KEY|_TOKEN|_SECRET|_KEY|_PASSWORD|ACCESS_KEY_ID)$")
PROVIDER_VARIABLES = (
    "OPENAI_API_KEY", "ANTHROPIC_API_KEY", "AZURE_API_KEY", "AZURE_OPENAI_API_KEY", "AZURE_AD_TOKEN",
    "GEMINI_API_KEY", "GOOGLE_API_KEY", "VERTEXAI_CREDENTIALS", "GROQ_API_KEY", "MISTRAL_API_KEY",
    "COHERE_API_KEY", "CO_API_KEY", "TOGETHERAI_API_KEY", "TOGETHER_API_KEY", "REPLICATE_API_KEY",
    "REPLICATE_API_TOKEN", "HF_TOKEN", "HUGGINGFACE_API_KEY", "HUGGING_FACE_HUB_TOKEN", "DEEPSEEK_API_KEY",
    "XAI_API_KEY", "OPENROUTER_API_KEY", "FIREWORKS_AI_API_KEY", "PERPLEXITYAI_API_KEY", "DATABRICKS_TOKEN",
    "AWS_ACCESS_KEY_ID", "AWS_SECRET_ACCESS_KEY", "AWS_SESSION_TOKEN", "LITELLM_API_KEY", "OLLAMA_API_KEY",
)
_KEY_SHAPES = re.compile(r"\b(sk-[A-Za-z0-9_\-]{6,}|sk-ant-[A-Za-z0-9_\-]{6,}|gsk_[A-Za-z0-9]{6,}|hf_[A-Za-z0-9]{6,}|AIza[0-9A-Za-z_\-]{10,})")
MARK = "[redacted]"
# Credentials inside URLs: the user:password part of http://user:password@host/..., and the
# values of query parameters named like a credential (?key=..., &api_key=..., &token=...).
_URL_USERINFO = re.compile(r"(\b[A-Za-z][A-Za-z0-9+.\-]*://)[^\s/?#@\"'<>\\]+@")
_CREDENTIAL_PARAM_NAME = r"[A-Za-z0-9_.\-]*(?:key|token|secret|password|passwd|pwd|sig|signature|auth)"
_URL_CREDENTIAL_PARAM = re.compile(rf"([?&;]{_CREDENTIAL_PARAM_NAME}=)[^&#\s\"'<>\\]+", re.IGNORECASE)

_remembered: set[str] = set()
_lock = threading.Lock()


def remember(value: str | None) -> None:
    """Treat ``value`` (a key handed to a run directly) as a secret from now on."""
    if value and len(value) >= 6:
        with _lock:
            _remembered.add(value)


def secrets() -> list[str]:
    """Every secret value known now, longest first (so no key is left half-replaced)."""
    found = set(_remembered)
    for name, value in os.environ.items():
        upper = name.upper()
        if value and len(value) >= 6 and (upper in PROVIDER_VARIABLES or _KEY_NAMES.search(upper)):
            found.add(value)
    return sorted(found, key=len, reverse=True)


def redact(text: str) -> str:
    """Replace the values of key-like environment variables, key-shaped strings and
    credentials written into URLs."""
    if not text:
        return text
    for value in secrets():
        if value in text:
            text = text.replace(value, MARK)
    text = _URL_USERINFO.sub(lambda m: m.group(1) + MARK + "@", text)
    text = _URL_CREDENTIAL_PARAM.sub(lambda m: m.group(1) + MARK, text)
    return _KEY_SHAPES.sub(MARK, text)


def remember_url(url: str | None) -> None:
    """Treat the password and credential parameters written into ``url`` as secrets, so an
    error message quoting just the password (not the whole URL) is redacted too."""
    if not url:
        return
    from urllib.parse import parse_qsl, urlsplit

    try:
        parts = urlsplit(url)
        remember(parts.password)
        for name, value in parse_qsl(parts.query):
            if re.fullmatch(_CREDENTIAL_PARAM_NAME, name, re.IGNORECASE):
                remember(value)
    except ValueError:
        pass


def redact_value(value):
    """``redact`` applied to every string inside a JSON-like value."""
    if isinstance(value, str):
        return redact(value)
    if isinstance(value, list):
        return [redact_value(v) for v in value]
    if isinstance(value, dict):
        return {k: redact_value(v) for k, v in value.items()}
    return value
