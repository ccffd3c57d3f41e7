#pragma once
// The parameter panel, generated from a ParamTable: one group box per group,
// Double/Int -> slider + spin box, Bool -> check box, Choice -> combo box;
// tooltips from the help text, the unit in the label. Preset load/save.
// Never bound by object name to anything: the table is the only source.
#include <map>
#include <string>

#include <QWidget>

#include "sightline/common/params.hpp"
#include "sightline/widgets/metatypes.hpp"

class QFormLayout;
class QLabel;

namespace sightline::gui {

class ParamPanel : public QWidget {
  Q_OBJECT
 public:
  ParamPanel(const ParamTable& table, const ParamValues& initial, QWidget* parent = nullptr);
  const ParamValues& values() const { return values_; }
  // The control generated for a key (slider for numbers, QCheckBox, QComboBox); nullptr if none.
  QWidget* controlFor(const std::string& key) const;
  int controlCount() const { return static_cast<int>(controls_.size()); }

 public slots:
  // Replace all values (e.g. after loading a preset); emits paramsChanged once.
  void setValues(const sightline::ParamValues& v);
  // Return an error message or empty; errors are also emitted as statusMessage, never thrown.
  QString loadPresetFile(const QString& path);
  QString savePresetFile(const QString& path);
  void resetToDefaults();

 signals:
  void paramsChanged(const sightline::ParamValues& values);
  void statusMessage(const QString& text);
  // A preset file was loaded or saved (the settings file remembers it).
  void presetFileChanged(const QString& path);

 private:
  struct Control {
    const ParamSpec* spec = nullptr;
    QWidget* main = nullptr;  // slider / check box / combo
    QWidget* spin = nullptr;  // spin box for numbers
  };
  void build();
  // One parameter's editor (check box, combo, or slider + spin box), added to the form.
  Control makeControl(const ParamSpec& s, QWidget* inner, QLabel* lab, QFormLayout* form);
  void applyFromControl(const std::string& key, double value);
  void showValue(const Control& c, double value);
  void askLoad();
  void askSave();
  const ParamTable& table_;
  ParamValues values_;
  std::map<std::string, Control> controls_;
  QString lastDir_;
};

}  // namespace sightline::gui
