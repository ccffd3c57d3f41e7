#include "sightline/widgets/app_settings.hpp"

#include <cstdlib>

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonDocument>
#include <QJsonObject>
#include <QSaveFile>
#include <QStandardPaths>

namespace sightline::gui {
namespace {

constexpr const char* kFormat = "sightline-settings";

QJsonObject linkToJson(const ConnectionRequest& r) {
  return QJsonObject{{"protocol", r.protocol}, {"transport", r.transport}, {"serialPort", r.serialPort},
                     {"baud", r.baud}, {"host", r.host}, {"port", r.port}};
}

// Only the keys present with the right type are taken; false if one had the wrong type.
bool linkFromJson(const QJsonObject& o, ConnectionRequest& r) {
  bool ok = true;
  auto str = [&](const char* k, QString& out) {
    if (!o.contains(k)) return;
    if (o[k].isString()) out = o[k].toString();
    else ok = false;
  };
  auto num = [&](const char* k, int& out) {
    if (!o.contains(k)) return;
    if (o[k].isDouble()) out = o[k].toInt();
    else ok = false;
  };
  str("protocol", r.protocol);
  str("transport", r.transport);
  str("serialPort", r.serialPort);
  str("host", r.host);
  num("baud", r.baud);
  num("port", r.port);
  return ok;
}

}  // namespace

QString AppSettings::defaultPath() {
  return QDir(QStandardPaths::writableLocation(QStandardPaths::AppConfigLocation)).filePath("settings.json");
}

bool AppSettings::disabledByEnvironment() {
  const char* v = std::getenv("SIGHTLINE_NO_SETTINGS");
  return v && *v && *v != '0';
}

StoredSettings AppSettings::load(QString& warning) const {
  warning.clear();
  StoredSettings s;
  if (path_.isEmpty() || !QFileInfo::exists(path_)) return s;
  QFile f(path_);
  if (!f.open(QIODevice::ReadOnly)) {
    warning = QString("settings file %1 cannot be read (%2): defaults used").arg(path_, f.errorString());
    return s;
  }
  QJsonParseError perr;
  const QJsonDocument doc = QJsonDocument::fromJson(f.readAll(), &perr);
  if (perr.error != QJsonParseError::NoError || !doc.isObject() || doc.object()["format"].toString() != kFormat) {
    warning = QString("settings file %1 is not a Sightline settings file (%2): defaults used")
                  .arg(path_, perr.error != QJsonParseError::NoError ? perr.errorString() : QString("no \"format\":\"%1\"").arg(kFormat));
    return s;
  }
  const QJsonObject o = doc.object();
  StoredSettings r;
  bool ok = true;
  auto str = [&](const char* k, QString& out) {
    if (!o.contains(k)) return;
    if (o[k].isString()) out = o[k].toString();
    else ok = false;
  };
  QString geometry, state;
  str("source", r.source);
  str("camera", r.camera);
  str("preset", r.preset);
  str("geometry", geometry);
  str("windowState", state);
  r.geometry = QByteArray::fromBase64(geometry.toLatin1());
  r.windowState = QByteArray::fromBase64(state.toLatin1());
  if (o.contains("link")) {
    if (o["link"].isObject()) {
      r.hasLink = true;
      ok = linkFromJson(o["link"].toObject(), r.link) && ok;
    } else {
      ok = false;
    }
  }
  if (!ok) {
    warning = QString("settings file %1 has values of the wrong type: defaults used").arg(path_);
    return s;
  }
  return r;
}

QString AppSettings::save(const StoredSettings& s) const {
  if (path_.isEmpty()) return {};
  if (!QDir().mkpath(QFileInfo(path_).absolutePath()))
    return QString("cannot create the folder of %1").arg(path_);
  QJsonObject o{{"format", kFormat},
                {"version", 1},
                {"source", s.source},
                {"camera", s.camera},
                {"preset", s.preset},
                {"geometry", QString::fromLatin1(s.geometry.toBase64())},
                {"windowState", QString::fromLatin1(s.windowState.toBase64())}};
  if (s.hasLink) o["link"] = linkToJson(s.link);
  QSaveFile f(path_);
  if (!f.open(QIODevice::WriteOnly)) return QString("cannot write %1: %2").arg(path_, f.errorString());
  f.write(QJsonDocument(o).toJson(QJsonDocument::Indented));
  if (!f.commit()) return QString("cannot write %1: %2").arg(path_, f.errorString());
  return {};
}

}  // namespace sightline::gui
